#pragma once
// Prepared statements kept for reuse on one connection. Private to db/.

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

#include <cstddef>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace pickcell::db {

/// The statements of one connection, prepared once and kept by their SQL
/// text. Preparing is a third of what a trial read costs (about 25 µs a
/// statement against the few µs its steps take), and a trial's write or read
/// runs the same dozen texts every time. Not thread-safe, like the connection.
/// Destroy it before the connection: SQLite will not close one that still
/// has statements.
class StatementCache {
 public:
  /// Distinct texts kept; a text past it is prepared for each use (the
  /// filtered listings build theirs from their filters).
  static constexpr std::size_t kMaxTexts = 64;
  /// Idle copies kept of one text (a text in use while another use starts
  /// gets a copy of its own).
  static constexpr std::size_t kMaxCopies = 2;

  explicit StatementCache(SQLite::Database& db) : db_(db) {}
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;

  SQLite::Database& db() { return db_; }
  /// A statement of `sql`, reset and unbound: a kept one, or a new one.
  std::unique_ptr<SQLite::Statement> take(const std::string& sql);
  /// Keeps `statement` for the next use of its text, if there is room.
  /// It must have been reset and unbound.
  void keep(std::unique_ptr<SQLite::Statement> statement) noexcept;
  /// Statements kept and idle.
  std::size_t idle() const;

 private:
  SQLite::Database& db_;
  std::unordered_map<std::string, std::vector<std::unique_ptr<SQLite::Statement>>> idle_;
};

/// A statement taken from a StatementCache for one use, read and bound like a
/// SQLite::Statement. Its end resets it and clears its bindings before it goes
/// back: a SELECT left part-way through would otherwise keep the connection's
/// read snapshot open (and the publisher would see no new outbox rows).
class CachedStatement {
 public:
  CachedStatement(StatementCache& cache, const std::string& sql)
      : cache_(cache), statement_(cache.take(sql)) {}
  ~CachedStatement();
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;

  template <typename... Args>
  void bind(Args&&... args) {
    statement_->bind(std::forward<Args>(args)...);
  }
  int exec() { return statement_->exec(); }
  bool executeStep() { return statement_->executeStep(); }
  SQLite::Column getColumn(int index) { return statement_->getColumn(index); }
  void reset() { statement_->reset(); }
  /// For the helpers that bind or read a row of a plain statement.
  operator SQLite::Statement&() { return *statement_; }

 private:
  StatementCache& cache_;
  std::unique_ptr<SQLite::Statement> statement_;
};

}  // namespace pickcell::db
