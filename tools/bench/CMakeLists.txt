# tools/bench: Google Benchmark programs (FASTRACK_BENCHMARKS). Build them in a
# Release directory without sanitizers for figures worth quoting.
if(FASTRACK_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_kfpf kfpf_bench.cpp)
  target_link_libraries(bench_kfpf PRIVATE fastrack_build_flags fastrack_fusion benchmark::benchmark)
endif()
