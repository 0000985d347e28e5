# pickcell_db: the SQLite trial store. Links core only.
find_package(SQLiteCpp REQUIRED)
add_library(pickcell_db
  src/trace_blob.cpp
  src/trial_store.cpp
  src/trial_writer.cpp
  src/wilson.cpp
)
target_include_directories(pickcell_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(pickcell_db PUBLIC pickcell_core SQLiteCpp Threads::Threads PRIVATE pickcell_warnings)
