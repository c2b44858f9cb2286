include(GoogleTest)

# deltacast_add_unit_test(NAME name SOURCES a.cpp b.cpp LIBS deltacast::volume ...)
# One GoogleTest executable, its tests discovered into ctest.
function(deltacast_add_unit_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  deltacast_target_defaults(${T_NAME})
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endfunction()

set(DELTACAST_MPI_RANKS 1 2 3 4 7 8 CACHE STRING "Rank counts at which the MPI tests run")
set(DELTACAST_MPIEXEC_FLAGS --oversubscribe --allow-run-as-root --bind-to none
    CACHE STRING "Flags given to mpiexec by the MPI tests")

# deltacast_add_mpi_test(NAME name COMMAND exe args... [RANKS 1 2 4] [TIMEOUT s])
# Registers name.npN for each rank count; the command must reduce every rank's verdict.
function(deltacast_add_mpi_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "COMMAND;RANKS" ${ARGN})
  if(NOT T_RANKS)
    set(T_RANKS ${DELTACAST_MPI_RANKS})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  foreach(np IN LISTS T_RANKS)
    add_test(NAME ${T_NAME}.np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${DELTACAST_MPIEXEC_FLAGS}
                     ${T_COMMAND})
    set_tests_properties(${T_NAME}.np${np} PROPERTIES TIMEOUT ${T_TIMEOUT} PROCESSORS 1
                         LABELS mpi)
  endforeach()
endfunction()
