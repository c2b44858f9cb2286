# Reliability: the fault-injection hook, faults under mpiexec (a rank that dies, a full disk, a
# read-only folder) and bit-for-bit determinism of the EXR pixels.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

deltacast_add_unit_test(NAME fault_communicator_test SOURCES fault_communicator_test.cpp
                        LIBS deltacast::composite)

# Compares two EXRs bit for bit (used by the determinism test).
add_executable(exr_compare exr_compare.cpp)
target_link_libraries(exr_compare PRIVATE deltacast::app)
deltacast_target_defaults(exr_compare)

set(reliability_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
# The plain build runs the determinism and signal tests at 1 and 4 ranks; under the sanitizers,
# which look at deltacast's memory rather than at mpiexec's process handling, 4 ranks are enough.
set(reliability_ranks 1 4)
if(DELTACAST_SANITIZE)
  set(reliability_ranks 4)
endif()

add_test(NAME fault_rank_exit.np4
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.py
                 --exe $<TARGET_FILE:deltacast> --compare $<TARGET_FILE:exr_compare> --ranks 4
                 -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 4 ${DELTACAST_MPIEXEC_FLAGS})
set_tests_properties(fault_rank_exit.np4 PROPERTIES TIMEOUT 600 PROCESSORS 1 LABELS mpi
                     ENVIRONMENT "${reliability_env}")

foreach(np IN LISTS reliability_ranks)
  add_test(NAME determinism.np${np}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.py
                   --exe $<TARGET_FILE:deltacast> --compare $<TARGET_FILE:exr_compare>
                   -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${DELTACAST_MPIEXEC_FLAGS})
  set_tests_properties(determinism.np${np} PROPERTIES TIMEOUT 600 PROCESSORS 1 LABELS mpi
                       ENVIRONMENT "${reliability_env}")
endforeach()

# SIGINT and SIGTERM to mpiexec while frames are written: no temporary left, no process left.
foreach(np IN LISTS reliability_ranks)
  add_test(NAME signal_cleanup.np${np}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/signal_test.py
                   --exe $<TARGET_FILE:deltacast> --compare $<TARGET_FILE:exr_compare> --runs 4
                   -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${DELTACAST_MPIEXEC_FLAGS})
  set_tests_properties(signal_cleanup.np${np} PROPERTIES TIMEOUT 600 PROCESSORS 1 LABELS mpi
                       ENVIRONMENT "${reliability_env}")
endforeach()
