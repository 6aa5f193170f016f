# Google Benchmark programs (Debian's libbenchmark-dev). Run them from a Release build, e.g.
#   build/release/bench/bench_controller --benchmark_min_time=1
find_package(benchmark REQUIRED)

# The controller's per-tick cost: Controller::step for the shipped arbiters and the mobbing
# state machine. Links behaviours and arbiters directly (not vehicles::sim), since the
# controller is all it measures.
add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE vehicles::behaviors vehicles::arbiters
                      benchmark::benchmark vehicles_warnings)
target_compile_definitions(bench_controller PRIVATE VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The simulator's throughput in robot-steps per second (see bench/run).
# With the limit (limit.h), the hand-fused reference step it is timed against.
add_executable(bench_sim bench_sim.cpp limit.cpp limit_setup.cpp limit_collisions.cpp)
target_link_libraries(bench_sim PRIVATE vehicles::sim vehicles::builtins benchmark::benchmark vehicles_warnings)
target_compile_definitions(bench_sim PRIVATE VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# 24 simulated hours of 10 robots with the world's invariants checked every step (not a test:
# about half a minute; the result is in docs/long-run.md).
add_executable(long_run long_run.cpp)
target_link_libraries(long_run PRIVATE vehicles::sim vehicles::builtins vehicles_warnings)
target_compile_definitions(long_run PRIVATE VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
