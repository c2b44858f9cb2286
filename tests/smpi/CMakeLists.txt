if(DELTACAST_SMPI)
  # In the SMPI build: SimGrid's own reading of the generated networks, checked against the
  # mesh model's routes (run from the MPI build's tests below).
  add_executable(smpi_platform_check platform_check.cpp)
  target_link_libraries(smpi_platform_check
    PRIVATE deltacast_simgrid_network ${DELTACAST_SIMGRID_LIBRARY})
  deltacast_target_defaults(smpi_platform_check)
  return()
endif()

# In the MPI build, when SimGrid is installed: scripts/delta.sh builds the SMPI variant in
# build/smpi (once; later runs only check it is up to date), then the platform checks and the runs.
find_program(DELTACAST_SMPIRUN smpirun)
if(NOT DELTACAST_SMPIRUN OR DELTACAST_SANITIZE)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(smpi_build ${CMAKE_BINARY_DIR}/smpi)
set(smpi_env "DELTACAST_SMPI_BUILD=${smpi_build}")
add_test(NAME smpi.build COMMAND ${PROJECT_SOURCE_DIR}/scripts/delta.sh --build-only)
set_tests_properties(smpi.build PROPERTIES FIXTURES_SETUP smpi TIMEOUT 1800 LABELS smpi
                     ENVIRONMENT "${smpi_env}")
foreach(case IN ITEMS "mesh;3x3;8" "mesh;4x5;20" "mesh;1x7;7" "torus;4x6;24" "torus;3x5;15"
                      "mesh3d;2x3x4;24" "mesh;5x6;27;--whole-delta")
  string(REPLACE ";" "_" name "${case}")
  string(REPLACE "--" "" name "${name}")
  add_test(NAME smpi.platform.${name}
           COMMAND ${smpi_build}/tests/smpi/smpi_platform_check ${case})
  set_tests_properties(smpi.platform.${name} PROPERTIES FIXTURES_REQUIRED smpi LABELS smpi)
endforeach()
add_test(NAME smpi.run.np8
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/smpi_run_test.py
                 --delta ${PROJECT_SOURCE_DIR}/scripts/delta.sh -np 8
                 --exe $<TARGET_FILE:deltacast> --compare $<TARGET_FILE:exr_compare>
                 -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 8 ${DELTACAST_MPIEXEC_FLAGS})
set_tests_properties(smpi.run.np8 PROPERTIES FIXTURES_REQUIRED smpi TIMEOUT 300 LABELS smpi
                     ENVIRONMENT "${smpi_env};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
