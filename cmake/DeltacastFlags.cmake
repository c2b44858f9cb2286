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

# Common settings of a deltacast library or executable target.
function(deltacast_target_defaults target)
  target_link_libraries(${target} PRIVATE deltacast::warnings deltacast::sanitize deltacast_float)
endfunction()
