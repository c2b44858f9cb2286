# Google Benchmark micro-benchmarks of the hot loops, and the render speed table
# (render_bench --table, driven by scripts/bench_render.sh).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE deltacast::render deltacast::volume benchmark::benchmark)
# The caster's internal sampler and block caster are benchmarked directly.
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
deltacast_target_defaults(render_bench)
# The dvr sample loop against packet kernels that give the same bits (dvr_floor_bench.cpp); the
# packet kernels are compiled for their instruction sets and run only where the processor has them.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND
   CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_executable(dvr_floor_bench dvr_floor_bench.cpp dvr_floor_avx2.cpp dvr_floor_avx512.cpp)
  set_source_files_properties(dvr_floor_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  # AVX-512 F includes FMA: -ffp-contract=off (deltacast_float) keeps multiplies and adds apart.
  set_source_files_properties(dvr_floor_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx512f;-mavx512dq")
  target_link_libraries(dvr_floor_bench PRIVATE deltacast::render deltacast::volume
                                                benchmark::benchmark)
  target_include_directories(dvr_floor_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
  deltacast_target_defaults(dvr_floor_bench)
endif()
