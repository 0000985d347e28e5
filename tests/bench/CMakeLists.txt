add_executable(planner_bench planner_bench.cpp)
target_link_libraries(planner_bench PRIVATE pickcell_core pickcell_drivers pickcell_warnings
                                            benchmark::benchmark)
# A smoke run keeps the benchmarks compiling and running; the numbers come from a
# full run: build/release/tests/bench/planner_bench
add_test(NAME bench_smoke_planner
         COMMAND planner_bench --benchmark_filter=/10000 --benchmark_min_time=0.01)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE pickcell_core pickcell_drivers pickcell_warnings benchmark::benchmark)
add_test(NAME bench_smoke_sim COMMAND sim_bench --benchmark_filter=BM_SimBatch/20)

add_executable(db_bench db_bench.cpp)
target_link_libraries(db_bench PRIVATE pickcell_db pickcell_warnings benchmark::benchmark)
add_test(NAME bench_smoke_db COMMAND db_bench "--benchmark_filter=BM_LogTrial|BM_Stats/10000$" --benchmark_min_time=0.05)
