# The SMPI variant's tests (cmake/DeltacastSmpi.cmake), when it is built: SimGrid's own reading of
# the generated networks checked against the mesh model's routes, and runs of the module under
# smpirun through scripts/delta.sh, which finds everything built in this build folder.
if(NOT DELTACAST_HAVE_SMPI)
  return()
endif()
add_executable(smpi_platform_check platform_check.cpp)
target_link_libraries(smpi_platform_check
  PRIVATE deltacast_simgrid_network ${DELTACAST_SIMGRID_LIBRARY})
deltacast_target_defaults(smpi_platform_check)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(case IN ITEMS "mesh;3x3;8" "mesh;4x5;20" "mesh;1x7;7" "torus;4x6;24" "torus;3x5;15"
                      "mesh3d;2x3x4;24" "mesh;5x6;27;--whole-delta")
  string(REPLACE ";" "_" name "${case}")
  string(REPLACE "--" "" name "${name}")
  add_test(NAME smpi.platform.${name} COMMAND smpi_platform_check ${case})
  set_tests_properties(smpi.platform.${name} PROPERTIES LABELS smpi)
endforeach()
set(smpi_env DELTACAST_SMPI_BUILD=${CMAKE_BINARY_DIR} OMPI_ALLOW_RUN_AS_ROOT=1
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
add_test(NAME smpi.run.np8
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/smpi_run_test.py
                 --delta ${PROJECT_SOURCE_DIR}/scripts/delta.sh -np 8
                 --exe $<TARGET_FILE:deltacast> --compare $<TARGET_FILE:exr_compare>
                 -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 8 ${DELTACAST_MPIEXEC_FLAGS})
set_tests_properties(smpi.run.np8 PROPERTIES TIMEOUT 300 LABELS smpi
                     ENVIRONMENT "${smpi_env}")
