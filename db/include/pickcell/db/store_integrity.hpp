#pragma once
// The structural check of a trial database file. A store refuses a damaged
// file before it writes anything to it (no migration, no WAL switch, no
// recovery), so that what is left of the data can still be saved by hand.

#include <filesystem>
#include <string>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::db {

/// A database file whose SQLite structure is damaged (its quick_check or
/// integrity_check fails). Nothing was written to it.
class CorruptDatabase : public IoError {
 public:
  using IoError::IoError;
};

/// How thorough a check is.
enum class IntegrityDepth {
  kQuick,  ///< PRAGMA quick_check: pages, records, free lists; O(file size)
  kFull,   ///< PRAGMA integrity_check: also that every index matches its table
};

/// What a check found: SQLite's own lines, empty when the file is sound.
struct IntegrityReport {
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
};

/// Checks an existing database file over a read-only connection (it writes
/// nothing to the file). At most `max_problems` lines are kept. Throws IoError
/// when the file is missing, is not a database, or cannot be read.
IntegrityReport check_integrity(const std::filesystem::path& path, IntegrityDepth depth,
                                int max_problems = 100);

/// Throws CorruptDatabase, naming the file and the first problem, when an
/// existing, non-empty file fails quick_check; a missing or empty file passes
/// (opening it creates the database).
void refuse_corrupt_database(const std::filesystem::path& path);

}  // namespace pickcell::db
