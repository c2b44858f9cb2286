# Warnings and sanitizers as INTERFACE targets that every deltacast target links PRIVATE.
add_library(deltacast_warnings INTERFACE)
target_compile_options(deltacast_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
   -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
   -Wdouble-promotion -Wimplicit-fallthrough>
  $<$<BOOL:${DELTACAST_WERROR}>:-Werror>)
add_library(deltacast::warnings ALIAS deltacast_warnings)

add_library(deltacast_sanitize INTERFACE)
if(DELTACAST_SANITIZE)
  target_compile_options(deltacast_sanitize INTERFACE -fsanitize=address,undefined
                                                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(deltacast_sanitize INTERFACE -fsanitize=address,undefined)
endif()
add_library(deltacast::sanitize ALIAS deltacast_sanitize)

# Common settings of a deltacast library or executable target.
function(deltacast_target_defaults target)
  target_link_libraries(${target} PRIVATE deltacast::warnings deltacast::sanitize)
endfunction()
