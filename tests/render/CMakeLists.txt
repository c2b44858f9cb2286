deltacast_add_unit_test(NAME render_test
  SOURCES camera_test.cpp ray_caster_test.cpp transfer_function_test.cpp
  LIBS deltacast::render deltacast::volume)
