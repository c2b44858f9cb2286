# The README's shell blocks, run as pasted in a copy of the source tree (readme_blocks_test.py
# says what it changes and skips). Needs git to list the tracked files.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(Git QUIET)
if(NOT GIT_FOUND OR NOT EXISTS ${PROJECT_SOURCE_DIR}/.git)
  message(STATUS "readme test: needs git and a git checkout, not added")
  return()
endif()
if(DELTACAST_SANITIZE)
  return()  # the same blocks as the normal build, only slower
endif()
set(readme_args --source ${PROJECT_SOURCE_DIR} --build ${CMAKE_BINARY_DIR})
if(DELTACAST_HAVE_SMPI)
  list(APPEND readme_args --smpi)
endif()
add_test(NAME readme.blocks
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme_blocks_test.py ${readme_args})
set_tests_properties(readme.blocks PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS "readme;mpi")
