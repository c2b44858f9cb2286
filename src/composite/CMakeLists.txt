# deltacast::composite: region grid and assignment, visibility order, the communicator, the
# fragment wire format, redistribution, ordered compositing and gather.
add_library(deltacast_composite
  regions.cpp
  visibility.cpp
  communicator.cpp
  serial_communicator.cpp
  mpi_communicator.cpp
  wire_format.cpp
  exchange.cpp
  compositing.cpp
  gather.cpp
  fault_communicator.cpp)
add_library(deltacast::composite ALIAS deltacast_composite)
target_include_directories(deltacast_composite PUBLIC ${PROJECT_SOURCE_DIR}/include)
# MPI is an implementation detail: only mpi_communicator.cpp includes mpi.h.
target_link_libraries(deltacast_composite PUBLIC glm::glm PRIVATE MPI::MPI_CXX)
deltacast_target_defaults(deltacast_composite)
