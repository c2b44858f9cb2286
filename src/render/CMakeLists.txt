# deltacast::render: camera and rays, the min/max octree, transfer functions, the ray caster and
# adaptive sampling.
deltacast_add_library(render INSTALL
  SOURCES
    adaptive_sampling.cpp
    brick_need.cpp
    camera.cpp
    contribution_mask.cpp
    min_max_octree.cpp
    ray_caster.cpp
    sample_range.cpp
    transfer_function.cpp
  PUBLIC deltacast::volume glm::glm
  PRIVATE Threads::Threads)
