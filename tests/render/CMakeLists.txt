deltacast_add_unit_test(NAME render_test
  SOURCES acceleration_test.cpp brick_need_test.cpp camera_test.cpp min_max_octree_test.cpp ray_caster_test.cpp
          sample_range_test.cpp shading_test.cpp transfer_function_test.cpp
  LIBS deltacast::render deltacast::volume)
# The octree test checks the caster's internal fast sampler against VoxelBlock.
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
# The eight- and sixteen-lane kernels' objects, compiled for AVX2 and AVX-512, share no code with
# the others through the linker (src/render/CMakeLists.txt).
# Each entry: test name, source stem, flag, the external functions it may define, how many.
foreach(kernel IN ITEMS
        "avx2;dvr_kernels_avx2;avx2;BlockCaster::(cast_dvr_lanes8|cast_dvr_lanes8_pair|block8|step8);4"
        "light_avx2;dvr_light_avx2;avx2;detail::dvr_light8;1"
        "avx512;dvr_kernels_avx512;avx512f;BlockCaster::(cast_dvr_lanes16|cast_dvr_lanes16_pair|block16|walk16|step16);5")
  list(GET kernel 0 name)
  list(GET kernel 1 source)
  list(GET kernel 2 flag)
  list(GET kernel 3 symbols)
  list(GET kernel 4 count)
  get_source_file_property(kernel_options ${PROJECT_SOURCE_DIR}/src/render/${source}.cpp
                           TARGET_DIRECTORY deltacast_render COMPILE_OPTIONS)
  if(kernel_options MATCHES "-m${flag}" AND CMAKE_NM)
    add_test(NAME render_${name}_object
             COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:deltacast_render>"
                     -DSOURCE=${source} "-DSYMBOLS=${symbols}" -DCOUNT=${count}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/kernel_object_check.cmake)
  endif()
endforeach()
