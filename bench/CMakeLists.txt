# Google Benchmark micro-benchmarks of the hot loops, and the render speed table
# (render_bench --table, driven by scripts/bench_render.sh).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE deltacast::render deltacast::volume benchmark::benchmark)
# The caster's internal sampler and block caster are benchmarked directly.
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
deltacast_target_defaults(render_bench)
