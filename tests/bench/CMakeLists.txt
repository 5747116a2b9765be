# SPDX-License-Identifier: Apache-2.0
# Benchmarks (Google Benchmark): scripts/bench runs them and prints each figure beside its baseline.
find_package(benchmark REQUIRED)
add_executable(followd_bench kobuki_bench.cpp queue_bench.cpp perception_bench.cpp camera_path_bench.cpp
                             tracker_bench.cpp)
target_compile_options(followd_bench PRIVATE ${FOLLOWD_WARNINGS})
target_compile_definitions(followd_bench PRIVATE FOLLOWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(followd_bench PRIVATE followd_sim benchmark::benchmark benchmark::benchmark_main)

# scripts/bench's table on a short setting: every benchmark runs, every row of the table has its figures.
add_test(NAME bench_table COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench --build ${CMAKE_BINARY_DIR} --table-only
                                  --min-time 0.01)
set_tests_properties(bench_table PROPERTIES LABELS bench TIMEOUT 600)
