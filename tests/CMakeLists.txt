find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# Shared test helpers (synthetic shapes, transforms).
add_library(pickcell_test_support INTERFACE)
target_include_directories(pickcell_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

function(pickcell_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pickcell_server pickcell_test_support pickcell_warnings
                                        GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE PICKCELL_BIN="$<TARGET_FILE:pickcell>"
                                             PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

pickcell_test(core_tests
  core/geometry_test.cpp
  core/point_cloud_test.cpp
  core/pca_frame_test.cpp
  core/recipe_test.cpp
  core/meat/flat_grasp_test.cpp
  core/vector_code_test.cpp
  core/meat/regret_test.cpp
  core/meat/rolling_lift_test.cpp
  core/meat/edge_model_test.cpp
  core/meat/plan_svg_test.cpp
  core/lifecycle_test.cpp
  core/meat/pick_cycle_test.cpp
  core/packml_state_test.cpp
  core/bounded_queue_test.cpp
  core/meat/trial_classifier_test.cpp
  core/recipe_fields_test.cpp
  core/recipe_kinds_test.cpp
  core/meat/regrasp_policy_test.cpp
  core/meat/regrasp_cycle_test.cpp
)
pickcell_test(drivers_tests
  drivers/cloud_file_test.cpp
  drivers/meat/synthetic_cloud_test.cpp
  drivers/meat/box_stack_test.cpp
  drivers/meat/camera_render_test.cpp
  drivers/meat/cup_seal_test.cpp
  drivers/meat/ejector_test.cpp
  drivers/meat/lift_loads_test.cpp
  drivers/meat/referee_test.cpp
  drivers/meat/rim_contact_test.cpp
  drivers/meat/transfer_loads_test.cpp
  drivers/meat/sim_world_test.cpp
)
# Table I over 1000 trials per recipe and seed: about a minute, labelled slow
# (`ctest -LE slow` leaves it out).
add_executable(sim_table_i_tests drivers/meat/sim_table_i_test.cpp)
target_link_libraries(sim_table_i_tests PRIVATE pickcell_drivers pickcell_test_support
                                                pickcell_warnings GTest::gtest_main)
gtest_discover_tests(sim_table_i_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 300)
# Fake device peers that speak each real driver's wire protocol on loopback
# (a pseudo-terminal for serial links, a libmodbus server for an IO-Link master,
# RTDE/dashboard/script servers for a UR controller, which reuse the driver's
# private RTDE codec, hence pickcell_drivers).
add_library(pickcell_fakes STATIC fakes/smart_cup/fake_smart_cup_firmware.cpp
                                  fakes/encoder/fake_encoder.cpp
                                  fakes/iolink/fake_iolink_master.cpp
                                  fakes/modbus/loopback_modbus_server.cpp
                                  fakes/ur/fake_ur_controller.cpp)
target_include_directories(pickcell_fakes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pickcell_fakes PRIVATE pickcell_drivers pickcell_warnings Threads::Threads
                                             PkgConfig::MODBUS)
add_executable(device_driver_tests
  drivers/folder_camera/folder_cloud_camera_test.cpp
  drivers/iolink_modbus/iolink_vacuum_test.cpp
  drivers/iolink_modbus/scpsi_process_data_test.cpp
  drivers/modbus_encoder/modbus_encoder_conveyor_test.cpp
  drivers/smart_cup_serial/pressure_line_test.cpp
  drivers/smart_cup_serial/serial_chamber_sensor_test.cpp
  drivers/ur/dashboard_client_test.cpp
  drivers/ur/rtde_client_test.cpp
  drivers/ur/rtde_protocol_test.cpp
  drivers/ur/script_sender_test.cpp
  drivers/ur/fake_ur_controller_test.cpp
  drivers/ur/ur_robot_arm_test.cpp
  drivers/ur/ur_io_vacuum_test.cpp
  drivers/device_settings_test.cpp
)
target_link_libraries(device_driver_tests PRIVATE pickcell_drivers pickcell_fakes pickcell_warnings
                                                  GTest::gtest_main)
gtest_discover_tests(device_driver_tests DISCOVERY_TIMEOUT 60)
# Aravis's own fake GigE Vision camera is the genicam adapter's peer. It serves
# GVCP on 127.0.0.1's fixed port 3956 (the fake takes only an interface's own
# address), so these tests run one at a time.
add_executable(genicam_tests drivers/genicam/genicam_color_camera_test.cpp)
target_link_libraries(genicam_tests PRIVATE pickcell_drivers pickcell_warnings PkgConfig::ARAVIS
                                            GTest::gtest_main)
gtest_discover_tests(genicam_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
# A whole smart-cup cycle (core's PcbPickCycle) on the UR, smart-cup serial and
# GenICam drivers against their coupled fakes; Aravis's fake camera holds port
# 3956, so one at a time as genicam_tests.
add_executable(pcb_loopback_tests drivers/pcb_loopback/pcb_port_cycle_test.cpp)
target_link_libraries(pcb_loopback_tests PRIVATE pickcell_drivers pickcell_fakes
                                                 pickcell_test_support pickcell_warnings
                                                 PkgConfig::ARAVIS GTest::gtest_main)
gtest_discover_tests(pcb_loopback_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
pickcell_test(drivers_check_tests server/drivers_check_cli_test.cpp)
target_link_libraries(drivers_check_tests PRIVATE pickcell_fakes)
# The PCB cell's runtime on the UR, smart-cup and GenICam drivers against their
# coupled fakes (Aravis's fake camera: one at a time).
add_executable(pcb_cell_devices_tests server/pcb_cell_devices_test.cpp)
target_link_libraries(pcb_cell_devices_tests PRIVATE pickcell_server pickcell_fakes
                      pickcell_test_support pickcell_warnings PkgConfig::ARAVIS
                      GTest::gtest_main GTest::gmock)
target_compile_definitions(pcb_cell_devices_tests PRIVATE PICKCELL_BIN="$<TARGET_FILE:pickcell>"
                                                          PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(pcb_cell_devices_tests pickcell)
gtest_discover_tests(pcb_cell_devices_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
# The cell runtime on real drivers against the fake UR controller and IO-Link master.
pickcell_test(cell_devices_tests server/cell_devices_test.cpp)
target_link_libraries(cell_devices_tests PRIVATE pickcell_fakes)
pickcell_test(cell_mixed_devices_tests server/cell_mixed_devices_test.cpp)
target_link_libraries(cell_mixed_devices_tests PRIVATE pickcell_fakes)
pickcell_test(db_tests
  db/access_store_test.cpp
  db/cycle_recovery_test.cpp
  db/pcb_trial_store_test.cpp
  db/statement_cache_test.cpp
  db/store_integrity_test.cpp
  db/trial_store_test.cpp
)
pickcell_test(server_tests
  server/plan_cli_test.cpp
  server/food_cli_test.cpp
  server/food_recipe_cell_test.cpp
  server/pcb_sim_cli_test.cpp
  server/cycle_recovery_api_test.cpp
  server/db_check_test.cpp
  server/plan_latency_metrics_test.cpp
  server/db_cli_test.cpp
  server/health_test.cpp
  server/reclassify_cli_test.cpp
  server/access_cli_test.cpp
  server/api_test.cpp
  server/connection_limits_test.cpp
  server/auth_hardening_test.cpp
  server/role_matrix_test.cpp
  server/router_test.cpp
  server/security_headers_test.cpp
  server/server_loopback_test.cpp
  server/serve_shutdown_test.cpp
  server/static_files_test.cpp
  server/stream_backpressure_test.cpp
  server/hostile_input_test.cpp
  server/tls_test.cpp
  server/stream_revocation_test.cpp
  server/pcb_trials_api_test.cpp
  server/cell_kind_test.cpp
  server/pcb_cell_runtime_test.cpp
  server/recipe_seeding_test.cpp
)
add_dependencies(server_tests pickcell)
# The food cell in the server and the store (its own binary: it builds without
# the rest of server_tests).
pickcell_test(food_server_tests
  db/food_trial_store_test.cpp
  server/food_cell_runtime_test.cpp
  server/food_routes_test.cpp
)

# The operator console in Debian's chromium (playwright-core from web/node_modules,
# installed by scripts/web-build). Screenshots land in build/<preset>/screenshots.
add_test(NAME browser_console COMMAND node --test ${PROJECT_SOURCE_DIR}/tests/browser/)
set_tests_properties(browser_console PROPERTIES
  ENVIRONMENT "PICKCELL_BIN=$<TARGET_FILE:pickcell>;PICKCELL_SCREENSHOTS=${CMAKE_BINARY_DIR}/screenshots"
  TIMEOUT 300)

add_subdirectory(bench)

# The food cell's core (core/food): vision and grasp vectors, core only.
add_executable(food_core_tests
  core/food/belt_calibration_test.cpp
  core/food/belt_light_test.cpp
  core/food/adaptive_grasp_test.cpp
  core/food/command_link_test.cpp
  core/food/food_recipe_test.cpp
  core/food/pick_pipeline_test.cpp
  core/food/grasp_deformation_test.cpp
  core/food/grasp_vector_test.cpp
  core/food/grey_threshold_test.cpp
  core/food/inertia_vector_test.cpp
  core/food/product_blobs_test.cpp
  core/food/product_finder_test.cpp
  core/food/product_split_test.cpp
)
target_link_libraries(food_core_tests PRIVATE pickcell_core pickcell_warnings GTest::gtest_main)
target_compile_definitions(food_core_tests PRIVATE PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(food_core_tests DISCOVERY_TIMEOUT 60)
# The food cell's sim (drivers/sim/food): products and their images.
add_executable(food_drivers_tests drivers/food/food_image_test.cpp drivers/food/food_batch_test.cpp drivers/food/grasp_transition_test.cpp
  drivers/food/food_scene_test.cpp drivers/food/food_vision_accuracy_test.cpp)
target_link_libraries(food_drivers_tests PRIVATE pickcell_drivers pickcell_warnings GTest::gtest_main)
gtest_discover_tests(food_drivers_tests DISCOVERY_TIMEOUT 60)

# The PCB cell's core and sim (core/pcb, drivers/sim/pcb): they link only core
# and drivers, so they build without the server.
function(pickcell_pcb_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pickcell_drivers pickcell_warnings GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/drivers/pcb)
  target_compile_definitions(${name} PRIVATE PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
pickcell_pcb_test(pcb_core_tests
  core/pcb/belt_tracker_test.cpp
  core/pcb/chamber_direction_test.cpp
  core/pcb/grasp_point_test.cpp
  core/pcb/pcb_pick_cycle_test.cpp
  core/pcb/regrasp_sequencer_test.cpp
  core/pcb/smart_cup_classifier_test.cpp
  core/pcb/smart_cup_params_test.cpp
)
pickcell_pcb_test(pcb_drivers_tests
  drivers/pcb/belt_drag_test.cpp
  drivers/pcb/chamber_seal_test.cpp
  drivers/pcb/pcb_board_test.cpp
  drivers/pcb/pcb_record_test.cpp
  drivers/pcb/pcb_world_test.cpp
  drivers/pcb/sim_pcb_devices_test.cpp
)
add_executable(pcb_calibration drivers/pcb/pcb_calibration_main.cpp)
target_link_libraries(pcb_calibration PRIVATE pickcell_drivers pickcell_warnings)
target_compile_definitions(pcb_calibration PRIVATE PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Figs. 9-10 over 400 seeded trials per configuration (about 2 s each).
pickcell_pcb_test(pcb_calibration_tests drivers/pcb/pcb_calibration_test.cpp)

# The plant sink (issue 14 §3) against a real Mosquitto and PostgreSQL 15,
# started and stopped by the fixtures in tests/plant/.
pickcell_test(plant_sink_tests plant/plant_sink_test.cpp plant/plant_sink_cli_test.cpp
                               plant/plant_message_test.cpp plant/sim_plant_test.cpp
                               plant/plant_spool_test.cpp plant/plant_sink_oee_test.cpp
                               plant/plant_sink_tls_failure_test.cpp)
target_link_libraries(plant_sink_tests PRIVATE pickcell_plant_sink)
add_dependencies(plant_sink_tests pickcell)
# Many cells and two sinks at a broker start (issue 14: nothing acknowledged is lost).
pickcell_test(plant_restart_tests plant/broker_restart_test.cpp)
target_link_libraries(plant_restart_tests PRIVATE pickcell_plant_sink)

# Plant scale (issue 14): PackTags and OEE (pure core), and the plant side of
# the store and server (outbox, state history, MQTT publisher, /oee).
add_executable(plant_core_tests
  core/plant/oee_test.cpp
  core/plant/pack_tags_test.cpp
  core/plant/utc_instant_test.cpp
)
target_link_libraries(plant_core_tests PRIVATE pickcell_core pickcell_warnings GTest::gtest_main)
gtest_discover_tests(plant_core_tests DISCOVERY_TIMEOUT 60)
pickcell_test(plant_tests
  plant/mosquitto_connection_test.cpp
  plant/mqtt_publish_test.cpp
  plant/oee_api_test.cpp
  plant/plant_config_test.cpp
  plant/plant_store_test.cpp
)
find_package(PahoMqttCpp REQUIRED)  # the tests subscribe to what the cell publishes
target_link_libraries(plant_tests PRIVATE PahoMqttCpp::paho-mqttpp3)
add_dependencies(plant_tests pickcell)
