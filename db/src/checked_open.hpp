#pragma once
// How a TrialStore opens its file: refuse a damaged one first. Private to db/.

#include <SQLiteCpp/Database.h>

#include <filesystem>

namespace pickcell::db {

/// refuse_corrupt_database, then open_database: a damaged file throws
/// CorruptDatabase before anything (the WAL switch included) writes to it.
SQLite::Database open_checked_database(const std::filesystem::path& path);

}  // namespace pickcell::db
