# pickcell_server: the only library that knows all others (CLI today; HTTP later).
add_library(pickcell_server
  src/cli/db_commands.cpp
  src/cli/plan_command.cpp
  src/cli/sim_command.cpp
  src/cli/synth_command.cpp
  src/recipe_file.cpp
)
target_include_directories(pickcell_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pickcell_server
  PUBLIC pickcell_core pickcell_drivers pickcell_db CLI11::CLI11
  PRIVATE pickcell_warnings)

add_executable(pickcell src/main.cpp)
target_link_libraries(pickcell PRIVATE pickcell_server pickcell_warnings)
