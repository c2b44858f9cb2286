# deltacast::composite: region grid and assignment, visibility order, the communicator, the
# fragment wire format, redistribution, ordered compositing and gather.
# It uses render's image types (image.h) and nothing else of render.
deltacast_add_library(composite INSTALL
  SOURCES
    regions.cpp
    visibility.cpp
    communicator.cpp
    collective.cpp
    serial_communicator.cpp
    wire_format.cpp
    exchange.cpp
    compositing.cpp
    gather.cpp
    swap_schedule.cpp
    swap_composite.cpp
    swap_gather.cpp
    fault_communicator.cpp
  PUBLIC deltacast::render glm::glm
  PRIVATE Imath::Imath)

# The communicator over MPI, the one source of the folder that includes mpi.h, is a target of its
# own so that it is built once per mpi.h: Open MPI's for the program and the MPI tests, SMPI's for
# the SimGrid variant (cmake/DeltacastSmpi.cmake), whose clock is the simulated one and whose
# compute is injected into the simulation (DELTACAST_SMPI).
add_library(deltacast_mpi_communicator mpi_communicator.cpp)
add_library(deltacast::mpi_communicator ALIAS deltacast_mpi_communicator)
target_link_libraries(deltacast_mpi_communicator PUBLIC deltacast::composite PRIVATE MPI::MPI_CXX)
deltacast_target_defaults(deltacast_mpi_communicator)
if(DELTACAST_HAVE_SMPI)
  add_library(deltacast_smpi_communicator mpi_communicator.cpp)
  target_link_libraries(deltacast_smpi_communicator
    PUBLIC deltacast::composite PRIVATE deltacast::smpi_mpi)
  deltacast_target_defaults(deltacast_smpi_communicator)
endif()
