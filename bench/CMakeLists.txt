# Google Benchmark micro-benchmarks

# Not a micro-benchmark: peak memory of per-block reads of a large volume file (run by hand).
add_executable(volume_read_memory volume_read_memory.cpp)
target_link_libraries(volume_read_memory PRIVATE deltacast::volume ZLIB::ZLIB)
deltacast_target_defaults(volume_read_memory)
