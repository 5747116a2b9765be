# SPDX-License-Identifier: Apache-2.0
# Benchmarks (Google Benchmark): scripts/bench runs them and prints each figure beside its baseline.
find_package(benchmark REQUIRED)
add_executable(followd_bench kobuki_bench.cpp queue_bench.cpp perception_bench.cpp)
target_compile_options(followd_bench PRIVATE ${FOLLOWD_WARNINGS})
target_link_libraries(followd_bench PRIVATE followd_sim benchmark::benchmark benchmark::benchmark_main)
