# pickcell_server: the only library that knows all others: the CLI, the HTTP and
# WebSocket server, auth, the REST routes and the cell runtime.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(OpenSSL REQUIRED)  # HTTPS and WSS (the config's tls section)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(PahoMqttCpp REQUIRED)  # the plant's broker (Debian libpaho-mqttpp-dev ships the config)
# The cell's publisher: libmosquitto reports a PUBACK's reason code (paho C 1.3 does not).
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

# The OpenAPI document is a source file, compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json PICKCELL_OPENAPI_JSON)
configure_file(src/api/openapi_document.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)

add_library(pickcell_server
  src/api/admin_routes.cpp
  src/api/api_helpers.cpp
  src/api/food_routes.cpp
  src/api/cell_routes.cpp
  src/api/cell_snapshot.cpp
  src/api/oee_routes.cpp
  src/api/recipe_routes.cpp
  src/api/session_routes.cpp
  src/api/system_routes.cpp
  src/api/trial_routes.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
  src/auth/authenticator.cpp
  src/auth/login_limiter.cpp
  src/auth/rights.cpp
  src/cell/cell_runtime.cpp
  src/cell/cycle_worker.cpp
  src/cell/device_factory.cpp
  src/cell/device_supervisor.cpp
  src/cell/latency_summary.cpp
  src/cell/meat_trial_source.cpp
  src/cell/mirrored_robot.cpp
  src/cell/mirrored_vacuum.cpp
  src/cell/packml_controller.cpp
  src/cell/pcb_device_factory.cpp
  src/cell/pcb_port_trial_source.cpp
  src/cell/pcb_trial_source.cpp
  src/cell/food_trial_source.cpp
  src/cell/safety_watch.cpp
  src/cell/stream_pump.cpp
  src/cli/access_commands.cpp
  src/cli/calibrate_command.cpp
  src/cli/db_commands.cpp
  src/cli/deform_command.cpp
  src/cli/drivers_command.cpp
  src/cli/food_sim.cpp
  src/cli/plan_command.cpp
  src/cli/reclassify_command.cpp
  src/cli/serve_command.cpp
  src/cli/sim_command.cpp
  src/cli/sim_plant_command.cpp
  src/cli/synth_command.cpp
  src/cli/vision_command.cpp
  src/http/connection_slots.cpp
  src/http/http_session.cpp
  src/http/io_pool.cpp
  src/http/listener.cpp
  src/http/plain_http_session.cpp
  src/http/problem.cpp
  src/http/request_dispatcher.cpp
  src/http/router.cpp
  src/http/ssl_http_session.cpp
  src/http/static_files.cpp
  src/http/stream_hub.cpp
  src/http/stream_subscription.cpp
  src/http/tls_context.cpp
  src/http/websocket_session.cpp
  src/http/websocket_session_on.cpp
  src/pickcell_server.cpp
  src/plant/broker_address.cpp
  src/plant/mosquitto_connection.cpp
  src/plant/mqtt_publisher.cpp
  src/plant/oee_report.cpp
  src/plant/plant_config.cpp
  src/plant/sim_plant.cpp
  src/plant/tls_failure.cpp
  src/json_file.cpp
  src/recipe_file.cpp
  src/server_config.cpp
)
# The fuzz build (PICKCELL_FUZZ) needs the request pipeline, not the CLI: leaving
# the subcommands out saves a sixth of its compile time.
if(PICKCELL_FUZZ)
  get_target_property(pickcell_server_sources pickcell_server SOURCES)
  list(FILTER pickcell_server_sources EXCLUDE REGEX "^src/cli/")
  set_target_properties(pickcell_server PROPERTIES SOURCES "${pickcell_server_sources}")
endif()
target_include_directories(pickcell_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/api)
target_link_libraries(pickcell_server
  PUBLIC pickcell_core pickcell_drivers pickcell_db CLI11::CLI11 Boost::system spdlog::spdlog
         OpenSSL::SSL OpenSSL::Crypto
  PRIVATE PkgConfig::SODIUM PkgConfig::MOSQUITTO PahoMqttCpp::paho-mqttpp3 opencv_imgcodecs
          pickcell_warnings)

# Beast speaks std::string_view, like the rest of the code.
target_compile_definitions(pickcell_server PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)

add_executable(pickcell src/main.cpp)
target_link_libraries(pickcell PRIVATE pickcell_server pickcell_warnings)

# The plant sink (issue 14 §3: `pickcell plant-sink`, MQTT in, PostgreSQL
# out). A library of its own, so that libpqxx reaches only it.
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)  # PQconninfoParse checks --postgres
add_library(pickcell_plant_sink
  src/plant_sink/metrics_listener.cpp
  src/plant_sink/oee_document.cpp
  src/plant_sink/plant_message.cpp
  src/plant_sink/plant_sink.cpp
  src/plant_sink/plant_sink_command.cpp
  src/plant_sink/postgres_writer.cpp
  src/plant_sink/sink_options.cpp
  src/plant_sink/spool.cpp
)
target_link_libraries(pickcell_plant_sink
  PUBLIC pickcell_server PahoMqttCpp::paho-mqttpp3 PkgConfig::PQXX PkgConfig::PQ
  PRIVATE pickcell_warnings)
target_link_libraries(pickcell PRIVATE pickcell_plant_sink)
