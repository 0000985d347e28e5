#include "pickcell/db/trial_store.hpp"

#include <SQLiteCpp/Statement.h>

#include <algorithm>
#include <string>

#include "checked_open.hpp"
#include "sqlite_common.hpp"
#include "statement_cache.hpp"
#include "trial_store_guarded.hpp"

// The store's methods live beside this file, one job each: trial_schema.cpp
// (schema and migrations), recipe_catalogue.cpp (recipes), trial_log.cpp (the
// writes of a cycle and its trials) and trial_queries.cpp (reads and stats).
// This file opens the store.

namespace pickcell::db {

TrialStore::TrialStore(const std::filesystem::path& path, StoreLimits limits, Recovery recovery)
    : path_(path.string()),
      db_(open_checked_database(path)),
      statements_(std::make_unique<StatementCache>(db_)),
      limits_(limits) {
  if (limits.max_size_bytes > 0) {
    const std::int64_t page = db_.execAndGet("PRAGMA page_size").getInt64();
    db_.exec("PRAGMA max_page_count = " +
             std::to_string(std::max<std::int64_t>(1, limits.max_size_bytes / page)));
  }
  guarded("prepare the database", [&] {
    migrate();
    ensure_plant_tables();
    if (recovery == Recovery::kAbortInterrupted) abort_interrupted_trials();
  });
}

TrialStore::~TrialStore() = default;

}  // namespace pickcell::db
