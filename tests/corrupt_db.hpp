#pragma once
// Test helper: a trial database damaged the way a failing disk damages one,
// deterministically, and the file's bytes to show that nothing wrote to it.

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/trial_store.hpp"

namespace pickcell::test {

/// The whole file, byte for byte.
inline std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Writes a sound trial database (a cycle of a few trials) at `path`.
inline void write_trial_db(const std::filesystem::path& path) {
  db::TrialStore store(path);
  const Recipe recipe = *builtin_recipe("belly-flat");
  const auto version = store.save_recipe(recipe);
  const auto cycle = store.start_cycle(version, 4);
  for (std::uint64_t i = 0; i < 4; ++i) store.begin_trial(cycle, version, recipe, i);
  store.end_cycle(cycle, "stopped");
}

/// Damages a closed trial database in place, keeping its size: points the
/// first cell of the trials_by_outcome index's root page past the end of the
/// page. quick_check and integrity_check both report the page ("Offset 65535
/// out of range"), while the schema page still reads, so the file opens as a
/// database.
inline void damage_trial_db(const std::filesystem::path& path) {
  // The last connection's close checkpointed the WAL into the file.
  ASSERT_FALSE(std::filesystem::exists(path.string() + "-wal"));
  std::int64_t page = 0, page_size = 0;
  {
    SQLite::Database raw(path.string(), SQLite::OPEN_READONLY);
    page = raw.execAndGet("SELECT rootpage FROM sqlite_master WHERE name = 'trials_by_outcome'")
               .getInt64();
    page_size = raw.execAndGet("PRAGMA page_size").getInt64();
  }
  ASSERT_GT(page, 1);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  const std::streamoff start = (page - 1) * page_size;
  file.seekg(start);
  const int type = file.get();
  // A b-tree page header is 8 bytes on a leaf, 12 on an interior page; the
  // cell pointer array follows it.
  ASSERT_TRUE(type == 0x0a || type == 0x02) << "not an index page: " << type;
  file.seekp(start + (type == 0x0a ? 8 : 12));
  file.write("\xff\xff", 2);
  ASSERT_TRUE(file.flush());
}

/// A sound trial database, then damaged (see damage_trial_db).
inline void write_corrupt_trial_db(const std::filesystem::path& path) {
  write_trial_db(path);
  damage_trial_db(path);
}

}  // namespace pickcell::test
