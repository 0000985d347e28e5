// The sink's durable spool in SQLite (raw C API: the error codes decide the
// words, and no library text reaches the operator unchecked).

#include "pickcell/server/plant_sink/spool.hpp"

#include <sqlite3.h>

#include <system_error>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::plant {

namespace {

// PRAGMA application_id of a spool ("pcks"): a file with another id is some
// other program's and is never written to.
constexpr int kApplicationId = 0x70636b73;

}  // namespace

std::optional<SpoolSync> spool_sync_from(std::string_view text) {
  if (text == "normal") return SpoolSync::kNormal;
  if (text == "full") return SpoolSync::kFull;
  return std::nullopt;
}

const char* to_string(SpoolSync sync) { return sync == SpoolSync::kFull ? "full" : "normal"; }

void Spool::fail(const std::string& doing, int rc) const {
  std::string why;
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      why = "it is in use by another process (another sink with the same --spool?)";
      break;
    case SQLITE_NOTADB:
      why = "it is not a plant-sink spool (not an SQLite file)";
      break;
    case SQLITE_CANTOPEN:
      why = "it cannot be opened (no such directory, a directory, or no permission)";
      break;
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_AUTH:
      why = "it is read-only";
      break;
    case SQLITE_FULL:
      why = "the disk is full";
      break;
    case SQLITE_IOERR:
      why = "an I/O error";
      break;
    case SQLITE_CORRUPT:
      why = "it is damaged";
      break;
    default:
      why = printable(sqlite3_errstr(rc), 120);
  }
  throw IoError("spool " + printable(path_.string(), 256) + ": " + doing + " failed: " + why);
}

void Spool::exec(const char* sql) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) fail("opening", rc);
}

Spool::Spool(std::filesystem::path path, SpoolSync sync) : path_(std::move(path)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec))
    throw IoError("spool " + printable(path_.string(), 256) +
                  ": is a directory; --spool names a file");
  const int rc =
      sqlite3_open_v2(path_.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  try {
    if (rc != SQLITE_OK) fail("opening", rc);
    sqlite3_extended_result_codes(db_, 1);
    // One process owns the spool: EXCLUSIVE keeps the file locked from the
    // first write below until close, so a second sink on the same file is
    // refused at once instead of interleaving with this one. It also keeps
    // WAL's index in memory (no -shm file).
    exec("PRAGMA locking_mode=EXCLUSIVE");
    sqlite3_busy_timeout(db_, 200);
    int app_id = 0;
    int tables = 0;
    bool ours = false;
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, "PRAGMA application_id", -1, &s, nullptr) != SQLITE_OK)
      fail("opening", sqlite3_errcode(db_));
    int step = sqlite3_step(s);
    if (step == SQLITE_ROW) app_id = sqlite3_column_int(s, 0);
    sqlite3_finalize(s);
    if (step != SQLITE_ROW) fail("opening", step);
    if (sqlite3_prepare_v2(db_, "SELECT name FROM sqlite_master WHERE type = 'table'", -1, &s,
                           nullptr) != SQLITE_OK)
      fail("opening", sqlite3_errcode(db_));
    while ((step = sqlite3_step(s)) == SQLITE_ROW) {
      ++tables;
      const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
      ours = ours || (name != nullptr && std::string_view(name) == "spool");
    }
    sqlite3_finalize(s);
    if (step != SQLITE_DONE) fail("opening", step);
    if ((app_id != 0 && app_id != kApplicationId) || (tables > 0 && !(ours && tables == 1)) ||
        (app_id == 0 && tables > 0))
      throw IoError("spool " + printable(path_.string(), 256) +
                    ": is not a plant-sink spool (another program's SQLite file); not touched");
    // Only now anything is written. WAL + NORMAL: a commit is a write into
    // the WAL, no fsync, so it survives the process being killed (the kernel
    // has it) at one write per record; FULL fsyncs per record on paho's
    // thread, for a host that may lose power (db/PLANT.md weighs the two).
    exec("PRAGMA journal_mode=WAL");
    exec(sync == SpoolSync::kFull ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
    // The first write takes the exclusive lock (or fails busy here).
    exec("BEGIN IMMEDIATE");
    exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
    exec(
        "CREATE TABLE IF NOT EXISTS spool (id INTEGER PRIMARY KEY, topic BLOB NOT NULL, "
        "payload BLOB NOT NULL, received_ms INTEGER NOT NULL)");
    exec("COMMIT");
    auto prepare = [&](const char* sql, sqlite3_stmt** out) {
      const int prc = sqlite3_prepare_v2(db_, sql, -1, out, nullptr);
      if (prc != SQLITE_OK) fail("opening", prc);
    };
    prepare("INSERT INTO spool (topic, payload, received_ms) VALUES (?, ?, ?)", &append_);
    prepare("SELECT id, topic, payload, received_ms FROM spool ORDER BY id LIMIT ?", &front_);
    prepare("DELETE FROM spool WHERE id <= ?", &remove_);
    prepare("SELECT received_ms FROM spool ORDER BY id LIMIT 1", &oldest_);
    prepare("SELECT count(*) FROM spool", &s);
    step = sqlite3_step(s);
    if (step == SQLITE_ROW) size_ = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    if (step != SQLITE_ROW) fail("opening", step);
  } catch (...) {
    for (sqlite3_stmt* st : {append_, front_, remove_, oldest_}) sqlite3_finalize(st);
    sqlite3_close(db_);
    throw;
  }
}

Spool::~Spool() {
  for (sqlite3_stmt* st : {append_, front_, remove_, oldest_}) sqlite3_finalize(st);
  const bool empty = size_ == 0;
  sqlite3_close(db_);
  if (empty) {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    std::filesystem::remove(path_.string() + "-wal", ignored);
    std::filesystem::remove(path_.string() + "-shm", ignored);
  }
}

void Spool::append(std::string_view topic, std::string_view payload,
                   std::int64_t received_unix_ms) {
  std::lock_guard lock(mutex_);
  // A null pointer would bind SQL NULL: an empty view is bound as "".
  sqlite3_bind_blob(append_, 1, topic.empty() ? "" : topic.data(), static_cast<int>(topic.size()),
                    SQLITE_STATIC);
  sqlite3_bind_blob(append_, 2, payload.empty() ? "" : payload.data(),
                    static_cast<int>(payload.size()), SQLITE_STATIC);
  sqlite3_bind_int64(append_, 3, received_unix_ms);
  const int rc = sqlite3_step(append_);
  sqlite3_reset(append_);
  sqlite3_clear_bindings(append_);
  if (rc != SQLITE_DONE) fail("storing a record", rc);
  ++size_;
}

std::vector<SpooledMessage> Spool::front(int n) {
  std::lock_guard lock(mutex_);
  std::vector<SpooledMessage> out;
  sqlite3_bind_int(front_, 1, n);
  int rc = 0;
  while ((rc = sqlite3_step(front_)) == SQLITE_ROW) {
    SpooledMessage m;
    m.id = sqlite3_column_int64(front_, 0);
    auto blob = [&](int column) {
      const auto* data = static_cast<const char*>(sqlite3_column_blob(front_, column));
      const int bytes = sqlite3_column_bytes(front_, column);
      return data == nullptr ? std::string() : std::string(data, static_cast<std::size_t>(bytes));
    };
    m.topic = blob(1);
    m.payload = blob(2);
    m.received_unix_ms = sqlite3_column_int64(front_, 3);
    out.push_back(std::move(m));
  }
  sqlite3_reset(front_);
  if (rc != SQLITE_DONE) fail("reading", rc);
  return out;
}

void Spool::remove_through(std::int64_t id) {
  std::lock_guard lock(mutex_);
  sqlite3_bind_int64(remove_, 1, id);
  const int rc = sqlite3_step(remove_);
  sqlite3_reset(remove_);
  if (rc != SQLITE_DONE) fail("removing stored records", rc);
  size_ -= sqlite3_changes(db_);
}

std::int64_t Spool::oldest_received_unix_ms() {
  std::lock_guard lock(mutex_);
  const int rc = sqlite3_step(oldest_);
  const std::int64_t at = rc == SQLITE_ROW ? sqlite3_column_int64(oldest_, 0) : -1;
  sqlite3_reset(oldest_);
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) fail("reading", rc);
  return at;
}

std::string Spool::synchronous() {
  std::lock_guard lock(mutex_);
  sqlite3_stmt* s = nullptr;
  int rc = sqlite3_prepare_v2(db_, "PRAGMA synchronous", -1, &s, nullptr);
  if (rc != SQLITE_OK) fail("reading", rc);
  rc = sqlite3_step(s);
  const int level = rc == SQLITE_ROW ? sqlite3_column_int(s, 0) : -1;
  sqlite3_finalize(s);
  if (rc != SQLITE_ROW) fail("reading", rc);
  switch (level) {
    case 0:
      return "OFF";
    case 1:
      return "NORMAL";
    case 2:
      return "FULL";
    case 3:
      return "EXTRA";
    default:
      return std::to_string(level);
  }
}

long Spool::size() const {
  std::lock_guard lock(mutex_);
  return size_;
}

}  // namespace pickcell::plant
