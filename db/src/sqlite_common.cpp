#include "sqlite_common.hpp"

#include <sqlite3.h>

#include "pickcell/core/errors.hpp"

namespace pickcell::db {
namespace {

// SQLite's memory statistics (on by default) take one process-wide mutex
// around every allocation of every connection. A process with many stores
// open at once (sim-plant's 50 cells, each with its writer and publisher)
// then spends its time waking the threads queued on it; nothing here reads
// the statistics. It must be set before SQLite is first used, so at load.
const int kMemoryStatisticsOff = sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);

}  // namespace

SQLite::Database open_database(const std::filesystem::path& path) {
  try {
    SQLite::Database db(path.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    // The busy timeout comes first: switching to WAL waits for readers that
    // another process (a stats query, a test) has open at that moment.
    db.exec("PRAGMA busy_timeout = 5000");
    db.exec("PRAGMA journal_mode = WAL");
    db.exec("PRAGMA synchronous = FULL");
    db.exec("PRAGMA foreign_keys = ON");
    // Reading the schema fails on a file that is not a database.
    db.execAndGet("SELECT count(*) FROM sqlite_master");
    return db;
  } catch (const SQLite::Exception& e) {
    throw IoError(path.string() + ": cannot open the trial database (" + e.what() + ")");
  }
}

}  // namespace pickcell::db
