deltacast_add_unit_test(NAME render_test
  SOURCES acceleration_test.cpp brick_need_test.cpp camera_test.cpp min_max_octree_test.cpp ray_caster_test.cpp
          sample_range_test.cpp shading_test.cpp transfer_function_test.cpp
  LIBS deltacast::render deltacast::volume)
# The octree test checks the caster's internal fast sampler against VoxelBlock.
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
