# deltacast::mesh_map: the virtual Delta's mesh, dimension-order routing and the paper's network
# model. Plain C++: no MPI.
deltacast_add_library(mesh_map INSTALL
  SOURCES
    mesh.cpp
    routing.cpp
    network_model.cpp
    node_model.cpp
    simgrid_platform.cpp
  PUBLIC deltacast::core glm::glm
  PRIVATE nlohmann_json::nlohmann_json)

if(DELTACAST_HAVE_SMPI)
  # The simulated Delta's network in SimGrid (with the SMPI variant only): the builder, and the
  # platform plugin that smpirun loads (scripts/delta.sh).
  add_library(deltacast_simgrid_network simgrid_network.cpp)
  target_link_libraries(deltacast_simgrid_network
    PUBLIC deltacast::mesh_map PRIVATE ${DELTACAST_SIMGRID_LIBRARY})
  deltacast_target_defaults(deltacast_simgrid_network)
  add_library(deltacast_simgrid_platform MODULE simgrid_platform_plugin.cpp)
  target_link_libraries(deltacast_simgrid_platform
    PRIVATE deltacast_simgrid_network ${DELTACAST_SIMGRID_LIBRARY})
  deltacast_target_defaults(deltacast_simgrid_platform)
endif()
