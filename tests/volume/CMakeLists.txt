# tests of deltacast::volume
deltacast_add_unit_test(NAME volume_tests
  SOURCES block_decomposition_test.cpp
          voxel_block_test.cpp
          gaussian_field_test.cpp
          volume_spec_test.cpp
          text_fields_test.cpp
          enum_names_test.cpp
  LIBS deltacast::volume)

# the volume file readers (each test writes its own small files into a temporary directory)
deltacast_add_unit_test(NAME volume_reader_tests
  SOURCES scalar_type_test.cpp
          raw_reader_test.cpp
          nrrd_test.cpp
          volume_source_test.cpp
  LIBS deltacast::volume ZLIB::ZLIB)
