# Benchmarks: Google Benchmark programs, never part of the test run (scripts/bench.sh runs them).
add_executable(bench_simulator bench_simulator.cpp)
target_link_libraries(bench_simulator PRIVATE emadiag_datasets emadiag_lib benchmark::benchmark emadiag_warnings)
add_executable(observer_bank_table observer_bank_table.cpp)
target_link_libraries(observer_bank_table PRIVATE emadiag_observers emadiag_datasets emadiag_lib Threads::Threads emadiag_warnings)
add_executable(bench_observers bench_observers.cpp)
target_link_libraries(bench_observers PRIVATE emadiag_observers emadiag_datasets emadiag_lib benchmark::benchmark emadiag_warnings)
