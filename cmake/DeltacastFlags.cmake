# Warnings and sanitizers as INTERFACE targets that every deltacast target links PRIVATE.
add_library(deltacast_warnings INTERFACE)
target_compile_options(deltacast_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
   -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
   -Wdouble-promotion -Wimplicit-fallthrough>
  $<$<BOOL:${DELTACAST_WERROR}>:-Werror>)
add_library(deltacast::warnings ALIAS deltacast_warnings)

# The renderer's exactness rests on every path evaluating a * b + c with the same two roundings
# (the vector lanes, the scalar loops, the sample-run search): no fused multiply-adds, even when
# a user builds with -march=native.
add_library(deltacast_float INTERFACE)
target_compile_options(deltacast_float INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# DELTACAST_FUZZ: clang's coverage instrumentation for libFuzzer on every deltacast target (the
# fuzz executables in tests/fuzz link -fsanitize=fuzzer), always with the sanitizers below.
option(DELTACAST_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies DELTACAST_SANITIZE)" OFF)
if(DELTACAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DELTACAST_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(DELTACAST_SANITIZE ON CACHE BOOL "Build with address and undefined-behaviour sanitizers" FORCE)
endif()

add_library(deltacast_sanitize INTERFACE)
if(DELTACAST_FUZZ)
  target_compile_options(deltacast_sanitize INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(DELTACAST_SANITIZE)
  target_compile_options(deltacast_sanitize INTERFACE -fsanitize=address,undefined
                                                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(deltacast_sanitize INTERFACE -fsanitize=address,undefined)
endif()
add_library(deltacast::sanitize ALIAS deltacast_sanitize)

# Common settings of a deltacast library or executable target. They are the build's own: an
# installed library does not pass them on (BUILD_INTERFACE).
function(deltacast_target_defaults target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:deltacast_warnings>
                        $<BUILD_INTERFACE:deltacast_sanitize> $<BUILD_INTERFACE:deltacast_float>)
endfunction()

# deltacast_add_library(LAYER SOURCES a.cpp ... [PUBLIC deps...] [PRIVATE deps...] [INSTALL])
# The library deltacast_LAYER (deltacast::LAYER), whose public headers are include/LAYER/deltacast/
# and are included as "deltacast/NAME.h": a target sees the headers of the layers it links and no
# others, so the include paths follow the dependency graph of docs/ARCHITECTURE.md. INSTALL puts
# the library and its headers in the installed package (find_package(deltacast)).
function(deltacast_add_library layer)
  cmake_parse_arguments(L "INSTALL" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target deltacast_${layer})
  add_library(${target} ${L_SOURCES})
  add_library(deltacast::${layer} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${layer})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/${layer}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  deltacast_target_defaults(${target})
  if(L_INSTALL)
    install(TARGETS ${target} EXPORT deltacastTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/${layer}/deltacast
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()
