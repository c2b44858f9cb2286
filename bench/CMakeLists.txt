# Google Benchmark micro-benchmarks
