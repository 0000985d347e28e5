#pragma once
// What every store in db/ opens its SQLite file with. Private to db/.

#include <SQLiteCpp/Database.h>

#include <filesystem>
#include <string>

#include "pickcell/core/utc_time.hpp"

namespace pickcell::db {

/// Opens (creating) a database in WAL mode with synchronous FULL, foreign keys
/// and a busy timeout; throws IoError for a file that is not a database.
SQLite::Database open_database(const std::filesystem::path& path);

}  // namespace pickcell::db
