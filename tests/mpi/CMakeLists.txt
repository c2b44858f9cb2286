# Whole-pipeline tests under mpirun, on the GoogleTest MPI main (each test's verdict from every rank).

# The GoogleTest main of the MPI tests: each test's verdict collected from every rank.
add_library(deltacast_mpi_test_main STATIC mpi_test_main.cpp)
target_link_libraries(deltacast_mpi_test_main
  PUBLIC deltacast::composite GTest::gtest PRIVATE deltacast::mpi_communicator MPI::MPI_CXX)
target_include_directories(deltacast_mpi_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
deltacast_target_defaults(deltacast_mpi_test_main)

add_executable(partition_mpi_test partition_mpi_test.cpp)
target_link_libraries(partition_mpi_test PRIVATE deltacast::app deltacast_mpi_test_main MPI::MPI_CXX)
deltacast_target_defaults(partition_mpi_test)
deltacast_add_mpi_test(NAME partition_invariance COMMAND $<TARGET_FILE:partition_mpi_test>
                       TIMEOUT 300)

add_executable(network_mpi_test network_mpi_test.cpp)
target_link_libraries(network_mpi_test PRIVATE deltacast::app deltacast_mpi_test_main)
deltacast_target_defaults(network_mpi_test)
deltacast_add_mpi_test(NAME virtual_network COMMAND $<TARGET_FILE:network_mpi_test> RANKS 2 4 7)

# --dump-local: data windows are the ranks' rectangles; the local images composited in visibility
# order give the frame.
add_executable(dump_local_mpi_test dump_local_mpi_test.cpp)
target_link_libraries(dump_local_mpi_test PRIVATE deltacast::app deltacast_mpi_test_main)
target_compile_definitions(dump_local_mpi_test PRIVATE DELTACAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
deltacast_target_defaults(dump_local_mpi_test)
deltacast_add_mpi_test(NAME dump_local COMMAND $<TARGET_FILE:dump_local_mpi_test> TIMEOUT 300)

# --algorithm image: frames equal object partition's, bricks moved equal a count from the need
# sets.
add_executable(image_partition_mpi_test image_partition_mpi_test.cpp)
target_link_libraries(image_partition_mpi_test PRIVATE deltacast::app deltacast_mpi_test_main)
deltacast_target_defaults(image_partition_mpi_test)
deltacast_add_mpi_test(NAME image_partition COMMAND $<TARGET_FILE:image_partition_mpi_test>)
