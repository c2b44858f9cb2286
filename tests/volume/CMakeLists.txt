# tests of deltacast::volume
deltacast_add_unit_test(NAME volume_tests
  SOURCES block_decomposition_test.cpp
          voxel_block_test.cpp
          gaussian_field_test.cpp
          volume_spec_test.cpp
  LIBS deltacast::volume)
