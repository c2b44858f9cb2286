# The AVX2 object of deltacast::render (dvr_kernels_avx2.cpp, compiled with -mavx2) must define no
# code the linker may take in place of another object's: a weak (inline or template) function it
# emits out of line would be AVX-encoded, and a binary linking that copy would fault on processors
# without AVX2 wherever the function is called. Passes when its only external code symbol is
# BlockCaster::cast_dvr_lanes8 and it has no weak code symbols.
#   cmake -DNM=<nm> -DOBJECTS=<the library's objects, ;-separated> -P avx2_object_check.cmake
set(object "")
foreach(o IN LISTS OBJECTS)
  if(o MATCHES "dvr_kernels_avx2\\.cpp\\.o(bj)?$")
    set(object "${o}")
  endif()
endforeach()
if(object STREQUAL "")
  message(FATAL_ERROR "no dvr_kernels_avx2 object among: ${OBJECTS}")
endif()
execute_process(COMMAND "${NM}" -C --defined-only "${object}" OUTPUT_VARIABLE symbols
                RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "${NM} failed on ${object}")
endif()
string(REPLACE "\n" ";" lines "${symbols}")
set(exported 0)
foreach(line IN LISTS lines)
  if(line MATCHES " W ")
    message(FATAL_ERROR "weak code in the AVX2 object (${object}): ${line}")
  elseif(line MATCHES " T ")
    if(NOT line MATCHES "BlockCaster::cast_dvr_lanes8")
      message(FATAL_ERROR "the AVX2 object defines more than cast_dvr_lanes8: ${line}")
    endif()
    math(EXPR exported "${exported} + 1")
  endif()
endforeach()
if(NOT exported EQUAL 1)
  message(FATAL_ERROR "the AVX2 object defines ${exported} external functions, not 1 (${object})")
endif()
message(STATUS "${object}: cast_dvr_lanes8 alone, no weak code")
