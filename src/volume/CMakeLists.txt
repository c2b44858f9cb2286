# deltacast::volume: grids, block decomposition, the analytic Gaussian sources, volume files.
deltacast_add_library(volume INSTALL
  SOURCES
    block_decomposition.cpp
    gaussian_field.cpp
    volume_spec.cpp
    scalar_type.cpp
    input_file.cpp
    posix_file.cpp
    raw_reader.cpp
    nrrd_header.cpp
    gzip_stream.cpp
    nrrd.cpp
    volume_source.cpp
  PUBLIC deltacast::core glm::glm
  PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
