# Tests of deltacast::composite: unit tests on one process, and the MPI exchange test.
deltacast_add_unit_test(NAME composite_test
  SOURCES
    regions_test.cpp
    visibility_test.cpp
    over_test.cpp
    wire_format_test.cpp
    wire_pixel_format_test.cpp
    serial_communicator_test.cpp
    compositing_test.cpp
    swap_composite_test.cpp
  LIBS deltacast::composite)

add_executable(exchange_mpi_test exchange_mpi_test.cpp)
target_link_libraries(exchange_mpi_test PRIVATE deltacast_mpi_test_main)
deltacast_target_defaults(exchange_mpi_test)
deltacast_add_mpi_test(NAME exchange_mpi_test COMMAND $<TARGET_FILE:exchange_mpi_test>
                       TIMEOUT 300)
