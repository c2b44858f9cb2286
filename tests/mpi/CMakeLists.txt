# Whole-pipeline tests under mpirun; each reduces every rank's verdict.
add_executable(partition_mpi_test partition_mpi_test.cpp)
target_link_libraries(partition_mpi_test PRIVATE deltacast::app MPI::MPI_CXX)
deltacast_target_defaults(partition_mpi_test)
deltacast_add_mpi_test(NAME partition_invariance COMMAND $<TARGET_FILE:partition_mpi_test>
                       TIMEOUT 300)
