# pickcell_db: the SQLite trial store and the server's users. Links core only.
find_package(SQLiteCpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(pickcell_db
  src/access_store.cpp
  src/access_schema.cpp
  src/cycle_recovery.cpp
  src/food_rows.cpp
  src/recipe_catalogue.cpp
  src/smart_cup_rows.cpp
  src/sqlite_common.cpp
  src/statement_cache.cpp
  src/store_integrity.cpp
  src/trace_blob.cpp
  src/plant_store.cpp
  src/trial_log.cpp
  src/trial_queries.cpp
  src/trial_schema.cpp
  src/trial_store.cpp
  src/trial_writer.cpp
  src/wilson.cpp
)
target_include_directories(pickcell_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(pickcell_db PUBLIC pickcell_core SQLiteCpp Threads::Threads PRIVATE PkgConfig::SODIUM pickcell_warnings)
