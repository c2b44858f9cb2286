cmake_minimum_required(VERSION 3.20)
project(deltacast VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "deltacast refuses in-source builds: configure with -B build")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DELTACAST_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(DELTACAST_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(DELTACAST_WERROR "Treat warnings as errors" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(DeltacastFlags)
include(DeltacastSmpi)

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(OpenEXR CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# deltacast::core: the headers every layer shares (checks, quoting of names in messages, clocks).
add_library(deltacast_core INTERFACE)
add_library(deltacast::core ALIAS deltacast_core)
set_target_properties(deltacast_core PROPERTIES EXPORT_NAME core)
target_include_directories(deltacast_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/core> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS deltacast_core EXPORT deltacastTargets)
install(DIRECTORY include/core/deltacast DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# deltacast::cli: what the programs' command lines share (options bound to typed fields through
# CLI11, the parse and its one-line refusals); headers only, not installed.
add_library(deltacast_cli INTERFACE)
add_library(deltacast::cli ALIAS deltacast_cli)
target_include_directories(deltacast_cli INTERFACE ${PROJECT_SOURCE_DIR}/include/cli)
target_link_libraries(deltacast_cli INTERFACE deltacast::core CLI11::CLI11)

add_subdirectory(src/volume)
add_subdirectory(src/render)
add_subdirectory(src/composite)
add_subdirectory(src/mesh_map)
add_subdirectory(src/app)
add_subdirectory(src/sim)

# cmake --install BUILD [--prefix DIR] puts the three programs in DIR/bin (default /usr/local);
# they need no file of the source tree (the transfer-function presets are compiled in). It also
# installs the libraries core, volume, render, composite and mesh_map with their headers and a
# CMake package: find_package(deltacast) gives deltacast::render, deltacast::mesh_map, ...
install(TARGETS deltacast deltacast-sim deltacast-model RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
include(CMakePackageConfigHelpers)
set(DELTACAST_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/deltacast)
install(EXPORT deltacastTargets NAMESPACE deltacast:: DESTINATION ${DELTACAST_CMAKE_DIR})
configure_package_config_file(cmake/deltacastConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/deltacastConfig.cmake INSTALL_DESTINATION ${DELTACAST_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/deltacastConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deltacastConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/deltacastConfigVersion.cmake
        DESTINATION ${DELTACAST_CMAKE_DIR})

# BUILD_TESTING (CTest's switch, on by default) builds the GoogleTest and MPI tests.
include(CTest)
if(BUILD_TESTING)
  find_package(GTest CONFIG REQUIRED)
  include(DeltacastTesting)
  add_subdirectory(tests)
endif()

if(DELTACAST_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()
