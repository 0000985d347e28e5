#pragma once
// The access store's own tables (users, API tokens, the audit log, browser
// sessions), kept apart from the trial tables' migrations. Private to db/.

#include <SQLiteCpp/Database.h>

namespace pickcell::db {

/// Creates the users, api_tokens, audit and sessions tables where they are
/// missing, in one transaction. Idempotent: files written before the split
/// (trial schema versions 4 to 6 made these tables) keep theirs as they are.
void ensure_access_schema(SQLite::Database& db);

}  // namespace pickcell::db
