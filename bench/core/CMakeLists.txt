# Micro-benchmarks of core/ (run: bench_core --benchmark_repetitions=5
# --benchmark_report_aggregates_only=true). Targets: exp_se3 < 100 ns,
# FK + all point Jacobians of a 13-joint tree < 5 µs, a 2000-correspondence
# constrained solve < 1 ms on one core.
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE lctrack_core benchmark::benchmark_main)
