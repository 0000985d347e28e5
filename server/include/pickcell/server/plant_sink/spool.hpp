#pragma once
// The sink's durable spool: what paho delivered, in a local SQLite file,
// until its batch is committed to PostgreSQL. paho sends a QoS 1 PUBACK only
// after the message callback returns (db/PLANT.md, "Acknowledgement"), and
// the callback returns only once the record is committed here, so a sink
// killed at any point has each record either still unacknowledged at the
// broker (which delivers it again) or in this file (which the next start
// stores first).

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace pickcell::plant {

/// How durable an append is when it returns (SQLite's PRAGMA synchronous, in
/// WAL mode). Both survive the sink's process being killed.
enum class SpoolSync {
  /// A commit is written into the WAL, not fsynced: a power cut or a kernel
  /// crash of the sink's host can lose the last appends (the broker has
  /// already been acknowledged them). About 15 to 25 µs an append here.
  kNormal,
  /// Each commit fsyncs the WAL before the append returns, so the PUBACK
  /// follows a record on disk: nothing acknowledged is lost to a power cut.
  /// It costs an fsync per record on paho's delivery thread, 250 to 670 µs
  /// on this machine's disk (db/PLANT.md), which bounds a sink's intake.
  kFull,
};

/// "normal" or "full"; nothing for anything else.
std::optional<SpoolSync> spool_sync_from(std::string_view text);
/// "normal" or "full".
const char* to_string(SpoolSync sync);

/// One spooled record, oldest first.
struct SpooledMessage {
  std::int64_t id = 0;  ///< increasing in arrival order
  std::string topic, payload;
  std::int64_t received_unix_ms = 0;  ///< wall clock: it must mean something after a restart
};

/// A FIFO of received messages in one SQLite file (WAL, synchronous NORMAL
/// by default: a committed append survives the process being killed, not a
/// power loss; FULL survives both, at an fsync per append; db/PLANT.md
/// weighs the two). One process at
/// a time: the file is locked while open. Thread-safe (one connection under a
/// mutex: paho's thread appends, the writer reads and removes).
class Spool {
 public:
  /// Opens or creates the spool at `path`. Throws IoError, in words, when it
  /// cannot be created or opened, is another program's file, or is held by
  /// another process.
  explicit Spool(std::filesystem::path path, SpoolSync sync = SpoolSync::kNormal);
  /// Closes it; an empty spool's files are removed, so a clean stop leaves
  /// nothing behind and a spool file that remains holds unstored records.
  ~Spool();
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;

  /// Appends one record in its own committed transaction. Throws IoError
  /// (disk full, I/O error); then nothing was appended.
  void append(std::string_view topic, std::string_view payload, std::int64_t received_unix_ms);
  /// The oldest `n` records (fewer when it holds fewer). Throws IoError.
  std::vector<SpooledMessage> front(int n);
  /// Removes every record up to and including `id`. Throws IoError.
  void remove_through(std::int64_t id);
  /// The oldest record's arrival, or -1 when empty. Throws IoError.
  std::int64_t oldest_received_unix_ms();
  /// Records held now.
  long size() const;
  /// PRAGMA synchronous as SQLite reports it on this connection ("NORMAL",
  /// "FULL", ...): what is in force, not what was asked. Throws IoError.
  std::string synchronous();
  const std::filesystem::path& path() const { return path_; }

 private:
  void exec(const char* sql);
  [[noreturn]] void fail(const std::string& doing, int rc) const;

  std::filesystem::path path_;
  mutable std::mutex mutex_;  // guards the connection, its statements and size_
  sqlite3* db_ = nullptr;
  sqlite3_stmt* append_ = nullptr;
  sqlite3_stmt* front_ = nullptr;
  sqlite3_stmt* remove_ = nullptr;
  sqlite3_stmt* oldest_ = nullptr;
  long size_ = 0;
};

}  // namespace pickcell::plant
