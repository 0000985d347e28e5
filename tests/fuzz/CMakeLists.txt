# libFuzzer targets, built only with PICKCELL_FUZZ=ON (the `fuzz` preset);
# scripts/fuzz builds `fuzz_targets` and runs each. See tests/fuzz/README.md.

function(pickcell_fuzz name library)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY PICKCELL_FUZZ_TARGETS ${name})
endfunction()

# Only what each target needs is built: the recipe target needs core alone.
pickcell_fuzz(fuzz_request pickcell_server request_fuzz.cpp)
target_compile_definitions(fuzz_request PRIVATE PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickcell_fuzz(fuzz_subscribe pickcell_server subscribe_fuzz.cpp)
pickcell_fuzz(fuzz_config pickcell_server config_fuzz.cpp)
pickcell_fuzz(fuzz_recipe pickcell_core recipe_fuzz.cpp)
pickcell_fuzz(fuzz_pcd pickcell_drivers cloud_file_fuzz.cpp)
target_compile_definitions(fuzz_pcd PRIVATE PICKCELL_FUZZ_EXTENSION=".pcd")
pickcell_fuzz(fuzz_ply pickcell_drivers cloud_file_fuzz.cpp)
target_compile_definitions(fuzz_ply PRIVATE PICKCELL_FUZZ_EXTENSION=".ply")

pickcell_fuzz(fuzz_smart_cup_line pickcell_drivers smart_cup_line_fuzz.cpp)
pickcell_fuzz(fuzz_rtde pickcell_drivers rtde_fuzz.cpp)
pickcell_fuzz(fuzz_food_vision pickcell_core food_vision_fuzz.cpp)
# The sink's parser alone: its sources over core (the message and the oee
# document's checks), not the sink's paho and libpqxx.
pickcell_fuzz(fuzz_plant_message pickcell_core plant_message_fuzz.cpp
              ${PROJECT_SOURCE_DIR}/server/src/plant_sink/plant_message.cpp
              ${PROJECT_SOURCE_DIR}/server/src/plant_sink/oee_document.cpp)
target_include_directories(fuzz_plant_message PRIVATE ${PROJECT_SOURCE_DIR}/server/include)

get_property(targets GLOBAL PROPERTY PICKCELL_FUZZ_TARGETS)
add_custom_target(fuzz_targets DEPENDS ${targets})
