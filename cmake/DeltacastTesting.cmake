include(GoogleTest)

# The unit tests share one precompiled header: GoogleTest, GLM and the standard headers most of
# them include, compiled once by deltacast_test_pch (an executable like the tests, so that its
# flags are theirs: a header built with other flags is refused, and with warnings as errors that
# fails the build). ccache caches such compiles only with the sloppiness below.
option(DELTACAST_TEST_PCH "Precompile the headers the unit tests share" ON)
if(DELTACAST_TEST_PCH)
  add_executable(deltacast_test_pch ${PROJECT_SOURCE_DIR}/tests/test_pch.cpp)
  target_link_libraries(deltacast_test_pch PRIVATE GTest::gtest GTest::gtest_main glm::glm)
  deltacast_target_defaults(deltacast_test_pch)
  target_precompile_headers(deltacast_test_pch PRIVATE
    <gtest/gtest.h> <glm/glm.hpp> <algorithm> <cmath> <cstdint> <cstdio> <cstring> <filesystem>
    <fstream> <limits> <memory> <random> <sstream> <string> <vector>)
endif()
set(deltacast_test_launcher)
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(deltacast_test_launcher ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CMAKE_CXX_COMPILER_LAUNCHER})
  if(DELTACAST_TEST_PCH)
    set_target_properties(deltacast_test_pch PROPERTIES CXX_COMPILER_LAUNCHER
                                                        "${deltacast_test_launcher}")
  endif()
endif()

# deltacast_add_unit_test(NAME name SOURCES a.cpp b.cpp LIBS deltacast::volume ...)
# One GoogleTest executable, its tests discovered into ctest.
function(deltacast_add_unit_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  deltacast_target_defaults(${T_NAME})
  if(DELTACAST_TEST_PCH)
    target_precompile_headers(${T_NAME} REUSE_FROM deltacast_test_pch)
    if(deltacast_test_launcher)
      set_target_properties(${T_NAME} PROPERTIES CXX_COMPILER_LAUNCHER "${deltacast_test_launcher}")
    endif()
  endif()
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
