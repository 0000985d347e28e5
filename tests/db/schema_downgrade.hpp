#pragma once
// Test helper: takes a current trial database back to an older schema, as a
// file written by an older pickcell would be, to test the migrations.

#include <SQLiteCpp/Database.h>

#include <string>

namespace pickcell::test {

// Version 10: before the food cell (no food rows; the kind CHECK without 'food').
inline void drop_v11(SQLite::Database& raw) {
  raw.exec("DROP TABLE food_trials; DROP TABLE food_unpicked;");
  const int cookie = raw.execAndGet("PRAGMA schema_version").getInt();
  raw.exec("PRAGMA writable_schema = ON");
  raw.exec(
      "UPDATE sqlite_schema SET sql = replace(sql, 'CHECK (kind IN (''meat'', ''pcb'', "
      "''food''))', 'CHECK (kind IN (''meat'', ''pcb''))') WHERE type = 'table' AND name = "
      "'trials'");
  raw.exec("PRAGMA schema_version = " + std::to_string(cookie + 1));
  raw.exec("PRAGMA writable_schema = OFF");
}

// Version 9: before cell kinds (every trial a meat trial; counts without kind).
inline void drop_v10(SQLite::Database& raw) {
  drop_v11(raw);
  raw.exec(R"sql(
    DROP TABLE chamber_chunks; DROP TABLE chamber_traces; DROP TABLE smart_cup_attempts;
    DROP TABLE smart_cup_trials; DROP INDEX trials_by_kind;
    ALTER TABLE trials DROP COLUMN jumps; ALTER TABLE trials DROP COLUMN kind;
    CREATE TABLE counts_v9 (day TEXT NOT NULL, recipe_name TEXT NOT NULL,
      strategy TEXT NOT NULL, product TEXT NOT NULL, outcome TEXT NOT NULL,
      attempts INTEGER NOT NULL, n INTEGER NOT NULL,
      PRIMARY KEY (day, recipe_name, strategy, product, outcome, attempts)) WITHOUT ROWID;
    INSERT INTO counts_v9 SELECT day, recipe_name, strategy, product, outcome, attempts, sum(n)
      FROM outcome_counts GROUP BY 1, 2, 3, 4, 5, 6;
    DROP TABLE outcome_counts; ALTER TABLE counts_v9 RENAME TO outcome_counts;
  )sql");
}

}  // namespace pickcell::test
