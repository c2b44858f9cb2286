add_library(deltacast_render
  adaptive_sampling.cpp
  camera.cpp
  contribution_mask.cpp
  min_max_octree.cpp
  ray_caster.cpp
  sample_range.cpp
  transfer_function.cpp)
add_library(deltacast::render ALIAS deltacast_render)
target_include_directories(deltacast_render PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(deltacast_render PUBLIC deltacast::volume glm::glm PRIVATE Threads::Threads)
deltacast_target_defaults(deltacast_render)
