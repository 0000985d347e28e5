// PRAGMA quick_check at open, and integrity_check for `pickcell db check`.

#include "pickcell/db/store_integrity.hpp"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <algorithm>
#include <mutex>
#include <optional>
#include <set>
#include <system_error>
#include <tuple>

#include "checked_open.hpp"
#include "sqlite_common.hpp"

namespace pickcell::db {
namespace {

/// SQLite's rows as single lines: a row can hold several, and the first is
/// headed "*** in database main ***".
void add_problem_lines(const std::string& row, std::vector<std::string>& problems) {
  std::size_t begin = 0;
  while (begin <= row.size()) {
    const std::size_t end = std::min(row.find('\n', begin), row.size());
    const std::string line = row.substr(begin, end - begin);
    if (!line.empty() && line.rfind("*** in database", 0) != 0) problems.push_back(line);
    begin = end + 1;
  }
}

/// A file as it was when it passed: the same device, inode, size and change
/// time. Any write changes the change time, and unlike the modification time
/// no program can set it back.
using FileState = std::tuple<dev_t, ino_t, off_t, std::int64_t>;

std::optional<FileState> file_state(const std::filesystem::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return std::nullopt;
  return FileState{
      info.st_dev, info.st_ino, info.st_size,
      static_cast<std::int64_t>(info.st_ctim.tv_sec) * 1000000000 + info.st_ctim.tv_nsec};
}

/// The files that passed quick_check in this process, unchanged since. The
/// server opens one file for several stores (trials, users, sessions): its
/// O(file size) check should run once at start-up, not once per store.
class PassedFiles {
 public:
  bool contains(const FileState& state) {
    std::lock_guard lock(mutex_);
    return passed_.count(state) > 0;
  }
  void add(const FileState& state) {
    std::lock_guard lock(mutex_);
    passed_.insert(state);
  }

 private:
  std::mutex mutex_;
  std::set<FileState> passed_;
};

PassedFiles& passed_files() {
  static PassedFiles files;
  return files;
}

}  // namespace

IntegrityReport check_integrity(const std::filesystem::path& path, IntegrityDepth depth,
                                int max_problems) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path.string() + ": no such database");
  IntegrityReport report;
  try {
    // Read-only: SQLite neither switches the journal mode, nor rolls back, nor
    // checkpoints on this connection, so the file's bytes stay as they are.
    SQLite::Database db(path.string(), SQLite::OPEN_READONLY);
    db.setBusyTimeout(5000);
    const char* pragma = depth == IntegrityDepth::kQuick ? "quick_check" : "integrity_check";
    SQLite::Statement check(db, std::string("PRAGMA ") + pragma + "(" +
                                    std::to_string(std::max(1, max_problems)) + ")");
    while (check.executeStep()) {
      const std::string line = check.getColumn(0).getString();
      if (line != "ok") add_problem_lines(line, report.problems);
    }
  } catch (const SQLite::Exception& e) {
    const int code = e.getErrorCode() & 0xff;  // the primary code of an extended one
    if (code == SQLITE_CORRUPT) {
      // The check stopped at damage it cannot walk past ("database disk
      // image is malformed"): that is a problem too.
      report.problems.push_back(e.what());
    } else {
      throw IoError(path.string() + ": cannot open the trial database (" + e.what() + ")");
    }
  }
  const auto limit = static_cast<std::size_t>(std::max(1, max_problems));
  if (report.problems.size() > limit) report.problems.resize(limit);
  return report;
}

void refuse_corrupt_database(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || std::filesystem::file_size(path, ec) == 0 || ec) return;
  const std::optional<FileState> before = file_state(path);
  if (before && passed_files().contains(*before)) return;
  const IntegrityReport report = check_integrity(path, IntegrityDepth::kQuick, 10);
  if (report.ok()) {
    if (before && file_state(path) == before) passed_files().add(*before);
    return;
  }
  throw CorruptDatabase(path.string() + ": the trial database is damaged (SQLite quick_check: " +
                        report.problems.front() +
                        "); it was left unchanged. Run `pickcell db check --db " + path.string() +
                        "` for the full report, and restore the file from a backup.");
}

SQLite::Database open_checked_database(const std::filesystem::path& path) {
  refuse_corrupt_database(path);
  return open_database(path);
}

}  // namespace pickcell::db
