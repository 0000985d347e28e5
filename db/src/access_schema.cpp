#include "access_schema.hpp"

#include <SQLiteCpp/Transaction.h>

namespace pickcell::db {

void ensure_access_schema(SQLite::Database& db) {
  // The columns are those trial schema versions 4 (users, tokens, audit) and
  // 6 (sessions) created, so old and new files have the same tables. A change
  // to them needs a versioned step here, like trial_schema.cpp's.
  SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
  db.exec(R"sql(
    CREATE TABLE IF NOT EXISTS users (
      id INTEGER PRIMARY KEY,
      name TEXT NOT NULL UNIQUE,
      role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'engineer', 'admin')),
      password_hash TEXT NOT NULL,
      locked INTEGER NOT NULL DEFAULT 0,
      created_utc TEXT NOT NULL,
      changed_utc TEXT NOT NULL
    );
    CREATE TABLE IF NOT EXISTS api_tokens (
      id INTEGER PRIMARY KEY,
      name TEXT NOT NULL UNIQUE,
      role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'engineer', 'admin', 'mes')),
      token_hash BLOB NOT NULL UNIQUE,
      created_utc TEXT NOT NULL,
      revoked_utc TEXT
    );
    CREATE TABLE IF NOT EXISTS audit (
      id INTEGER PRIMARY KEY,
      at_utc TEXT NOT NULL,
      actor TEXT NOT NULL,
      action TEXT NOT NULL,
      target TEXT NOT NULL,
      remote TEXT NOT NULL,
      result TEXT NOT NULL
    );
    CREATE TABLE IF NOT EXISTS sessions (
      id INTEGER PRIMARY KEY,
      secret_hash TEXT NOT NULL UNIQUE,
      user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
      csrf TEXT NOT NULL,
      created_utc TEXT NOT NULL,
      expires_unix_s REAL NOT NULL
    );
    CREATE INDEX IF NOT EXISTS sessions_by_user ON sessions (user_id);
  )sql");
  transaction.commit();
}

}  // namespace pickcell::db
