# deltacast::sim: serial simulations of the paper's redistribution experiments (Figs. 7-12), built
# from the renderer's own geometry (block decomposition, orthographic camera, ray-box test).
# Its headers are the programs' own (not installed).
deltacast_add_library(sim
  SOURCES
    sim_subsets.cpp
    sim_rotation.cpp
    sim_object_partition.cpp
    sim_image_partition.cpp
    sim_options.cpp
  PUBLIC deltacast::render deltacast::volume glm::glm
  PRIVATE deltacast::cli)

add_executable(deltacast-sim sim_main.cpp)
target_link_libraries(deltacast-sim PRIVATE deltacast::sim)
deltacast_target_defaults(deltacast-sim)

add_executable(deltacast-model model_main.cpp)
target_link_libraries(deltacast-model PRIVATE deltacast::mesh_map deltacast::cli)
deltacast_target_defaults(deltacast-model)
