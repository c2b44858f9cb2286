# An object of deltacast::render compiled for a wider instruction set (dvr_kernels_avx2.cpp with
# -mavx2, dvr_kernels_avx512.cpp with -mavx512f) must define no code the linker may take in place
# of another object's: a weak (inline or template) function it emits out of line would be encoded
# for that instruction set, and a binary linking that copy would fault on processors without it
# wherever the function is called. Passes when the object's external code symbols are COUNT
# functions matching SYMBOLS (a regular expression ending at the name, such as
# "BlockCaster::(block8|step8)") and it has no weak code symbols.
#   cmake -DNM=<nm> -DOBJECTS=<the library's objects, ;-separated> -DSOURCE=<file name stem>
#         -DSYMBOLS=<the members it defines> -DCOUNT=<how many> -P kernel_object_check.cmake
set(object "")
foreach(o IN LISTS OBJECTS)
  if(o MATCHES "${SOURCE}\\.cpp\\.o(bj)?$")
    set(object "${o}")
  endif()
endforeach()
if(object STREQUAL "")
  message(FATAL_ERROR "no ${SOURCE} object among: ${OBJECTS}")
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
    message(FATAL_ERROR "weak code in ${object}: ${line}")
  elseif(line MATCHES " T ")
    if(NOT line MATCHES "${SYMBOLS}\\(")
      message(FATAL_ERROR "${object} defines more than ${SYMBOLS}: ${line}")
    endif()
    math(EXPR exported "${exported} + 1")
  endif()
endforeach()
if(NOT exported EQUAL COUNT)
  message(FATAL_ERROR "${object} defines ${exported} external functions, not ${COUNT}")
endif()
message(STATUS "${object}: ${SYMBOLS} alone, no weak code")
