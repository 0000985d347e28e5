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
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace pickcell::plant {

/// One spooled record, oldest first.
struct SpooledMessage {
  std::int64_t id = 0;  ///< increasing in arrival order
  std::string topic, payload;
  std::int64_t received_unix_ms = 0;  ///< wall clock: it must mean something after a restart
};

/// A FIFO of received messages in one SQLite file (WAL, synchronous NORMAL:
/// a committed append survives the process being killed, not a power loss;
/// db/PLANT.md says why that is the right side of the trade). One process at
/// a time: the file is locked while open. Thread-safe (one connection under a
/// mutex: paho's thread appends, the writer reads and removes).
class Spool {
 public:
  /// Opens or creates the spool at `path`. Throws IoError, in words, when it
  /// cannot be created or opened, is another program's file, or is held by
  /// another process.
  explicit Spool(std::filesystem::path path);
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
