# Benchmarks: Google Benchmark programs, never part of the test run (scripts/bench.sh runs them).
add_executable(bench_simulator bench_simulator.cpp)
target_link_libraries(bench_simulator PRIVATE emadiag_datasets emadiag_lib benchmark::benchmark emadiag_warnings)
