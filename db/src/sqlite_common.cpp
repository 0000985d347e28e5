#include "sqlite_common.hpp"

#include <sqlite3.h>

#include <chrono>
#include <thread>

#include "pickcell/core/errors.hpp"

namespace pickcell::db {
namespace {

// SQLite's memory statistics (on by default) take one process-wide mutex
// around every allocation of every connection. A process with many stores
// open at once (sim-plant's 50 cells, each with its writer and publisher)
// then spends its time waking the threads queued on it; nothing here reads
// the statistics. It must be set before SQLite is first used, so at load.
const int kMemoryStatisticsOff = sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);

constexpr auto kBusyRetry = std::chrono::microseconds(200);
constexpr int kBusyTries = 25000;  // 5 s at least

/// SQLite's own busy timeout sleeps 1, 2, 5, 10, ... then 100 ms between
/// tries, so a writer that meets another connection's short transaction (the
/// publisher's outbox marks against the cell's trial commits, each a few ms)
/// sleeps on long after it ended, and both fall behind. Retrying every
/// 0.2 ms waits as long as the lock is held and no longer.
int retry_briefly(void*, int tries) {
  if (tries >= kBusyTries) return 0;
  std::this_thread::sleep_for(kBusyRetry);
  return 1;
}

}  // namespace

SQLite::Database open_database(const std::filesystem::path& path) {
  try {
    SQLite::Database db(path.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    // The busy timeout comes first: switching to WAL waits for readers that
    // another process (a stats query, a test) has open at that moment.
    sqlite3_busy_handler(db.getHandle(), retry_briefly, nullptr);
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
