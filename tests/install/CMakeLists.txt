# The installed package, used from outside the tree (find_package(deltacast)). Not in the
# sanitizer build: its libraries need the sanitizer runtime, which the package does not pass on.
if(NOT DELTACAST_SANITIZE)
  add_test(NAME install.find_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/scratch ${CMAKE_GENERATOR})
  set_tests_properties(install.find_package PROPERTIES TIMEOUT 300 LABELS install)
endif()
