# Whole-pipeline tests under mpirun; each reduces every rank's verdict.
add_executable(partition_mpi_test partition_mpi_test.cpp)
target_link_libraries(partition_mpi_test PRIVATE deltacast::app MPI::MPI_CXX)
deltacast_target_defaults(partition_mpi_test)
deltacast_add_mpi_test(NAME partition_invariance COMMAND $<TARGET_FILE:partition_mpi_test>
                       TIMEOUT 300)

add_executable(network_mpi_test network_mpi_test.cpp)
target_link_libraries(network_mpi_test PRIVATE deltacast::app MPI::MPI_CXX)
deltacast_target_defaults(network_mpi_test)
deltacast_add_mpi_test(NAME virtual_network COMMAND $<TARGET_FILE:network_mpi_test> RANKS 2 4 7)
