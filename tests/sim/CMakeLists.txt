# tests of deltacast::sim (the Figs. 7-12 simulations)
deltacast_add_unit_test(NAME sim_tests
  SOURCES sim_subsets_test.cpp
          sim_rotation_test.cpp
          sim_object_partition_test.cpp
          sim_image_partition_test.cpp
          sim_options_test.cpp
  LIBS deltacast::sim)
