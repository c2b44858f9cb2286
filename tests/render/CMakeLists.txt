deltacast_add_unit_test(NAME render_test
  SOURCES acceleration_test.cpp brick_need_test.cpp camera_test.cpp min_max_octree_test.cpp ray_caster_test.cpp
          sample_range_test.cpp shading_test.cpp transfer_function_test.cpp
  LIBS deltacast::render deltacast::volume)
# The octree test checks the caster's internal fast sampler against VoxelBlock.
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
# The eight-lane kernel's object, compiled for AVX2, shares no code with the others through the
# linker (src/render/CMakeLists.txt).
get_source_file_property(avx2_options ${PROJECT_SOURCE_DIR}/src/render/dvr_kernels_avx2.cpp
                         TARGET_DIRECTORY deltacast_render COMPILE_OPTIONS)
if(avx2_options MATCHES "-mavx2" AND CMAKE_NM)
  add_test(NAME render_avx2_object
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:deltacast_render>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/avx2_object_check.cmake)
endif()
