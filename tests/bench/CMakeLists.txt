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

# WebSocket fan-out against a `pickcell serve` child process; prints CPU and latency.
add_executable(stream_bench stream_bench.cpp)
target_link_libraries(stream_bench PRIVATE Boost::system nlohmann_json::nlohmann_json Threads::Threads
                                           pickcell_fakes pickcell_warnings)
target_compile_definitions(stream_bench PRIVATE PICKCELL_BIN="$<TARGET_FILE:pickcell>")
add_dependencies(stream_bench pickcell)
add_test(NAME bench_smoke_stream COMMAND stream_bench --clients 3 --seconds 1)
# The same with a real vacuum driver against the fake IO-Link master (target p99 30 ms).
add_test(NAME bench_smoke_stream_iolink COMMAND stream_bench --clients 3 --seconds 1 --vacuum iolink)

# The smart cup's haptic step (target 20 us) and 400 simulated PCB trials (target 10 s).
add_executable(haptic_bench haptic_bench.cpp)
target_link_libraries(haptic_bench PRIVATE pickcell_core pickcell_drivers pickcell_warnings
                                           benchmark::benchmark)
add_test(NAME bench_smoke_haptic
         COMMAND haptic_bench "--benchmark_filter=BM_HapticStep$|BM_Eq1Direction|BM_PcbTrials/20"
                 --benchmark_min_time=0.01)

# 400 recorded smart-cup trials as `pickcell sim --speed max` runs them (target 10 s),
# against the bare calibration harness: build/release/tests/bench/pcb_sim_bench
add_executable(pcb_sim_bench pcb_sim_bench.cpp)
target_link_libraries(pcb_sim_bench PRIVATE pickcell_core pickcell_drivers pickcell_warnings
                                            benchmark::benchmark)
add_test(NAME bench_smoke_pcb_sim COMMAND pcb_sim_bench "--benchmark_filter=/20/")

# RTDE at 500 Hz against the fake UR controller: packages received vs expected,
# and the arrival jitter (p50, p99). Full run: build/release/tests/bench/rtde_bench
add_executable(rtde_bench rtde_bench.cpp)
target_link_libraries(rtde_bench PRIVATE pickcell_drivers pickcell_fakes pickcell_warnings)
add_test(NAME bench_smoke_rtde COMMAND rtde_bench --hz 500 --seconds 0.5)

# The food cell: vision on a 640 x 480 frame with 5 products (target 1 ms), one
# grasp deformation (target 50 us).
add_executable(food_bench food_bench.cpp)
target_link_libraries(food_bench PRIVATE pickcell_drivers pickcell_warnings benchmark::benchmark)
add_test(NAME bench_smoke_food COMMAND food_bench --benchmark_min_time=0.01)

# From a protective stop injected mid-move in the fake UR controller to the cell
# runtime's cycle leaving Execute (target 20 ms): build/release/tests/bench/stop_bench
add_executable(stop_bench stop_bench.cpp)
target_link_libraries(stop_bench PRIVATE pickcell_server pickcell_fakes pickcell_warnings)
add_test(NAME bench_smoke_stop COMMAND stop_bench --runs 1)

# The plant sink end to end (issue 14): cells -> Mosquitto -> 2 sinks -> PostgreSQL 15.
# Numbers: build/release/tests/bench/plant_sink_bench --cells 50 --trials 20000
add_executable(plant_sink_bench plant_sink_bench.cpp)
target_link_libraries(plant_sink_bench PRIVATE pickcell_plant_sink CLI11::CLI11 pickcell_warnings)
add_test(NAME bench_smoke_plant_sink COMMAND plant_sink_bench --cells 4 --trials 400 --fast-db)

# The plant from real cells' outboxes (issue 14): sim-plant's cells -> Mosquitto
# -> 2 sinks -> PostgreSQL 15, live, a filled outbox's drain, and a broker outage.
# Numbers: build/release/tests/bench/plant_sim_bench --cells 50 --live 20 --backlog 40 --outage-s 60
# The smoke runs two sinks in the share group, as the numbers do; it fails on
# any trial lost or stored twice.
add_executable(plant_sim_bench plant_sim_bench.cpp)
target_link_libraries(plant_sim_bench PRIVATE pickcell_plant_sink CLI11::CLI11 pickcell_warnings)
add_test(NAME bench_smoke_plant_sim
         COMMAND plant_sim_bench --cells 3 --live 4 --backlog 6 --outage-s 2 --fast-db)

# A cell publisher's cost per plant record (issue 14): a stored meat trial read
# without its traces and made into its JSON, against the read with traces.
add_executable(plant_record_bench plant_record_bench.cpp)
target_link_libraries(plant_record_bench PRIVATE pickcell_server pickcell_drivers benchmark::benchmark
                                                 pickcell_test_support pickcell_warnings)
add_test(NAME bench_smoke_plant_record COMMAND plant_record_bench --benchmark_min_time=0.01)
