// TrialStore: the trial tables' schema and its forward migrations.

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <string>
#include <vector>

#include "pickcell/core/errors.hpp"
#include "pickcell/db/trial_store.hpp"

namespace pickcell::db {
namespace {

/// Each migration takes the schema from version i to i + 1.
const std::vector<const char*>& migrations() {
  static const std::vector<const char*> steps = {
      // 0 -> 1
      R"sql(
      CREATE TABLE recipes (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        created_utc TEXT NOT NULL
      );
      CREATE TABLE recipe_versions (
        id INTEGER PRIMARY KEY,
        recipe_id INTEGER NOT NULL REFERENCES recipes(id),
        version INTEGER NOT NULL,
        json TEXT NOT NULL,
        created_utc TEXT NOT NULL,
        UNIQUE (recipe_id, version)
      );
      CREATE TABLE cycles (
        id INTEGER PRIMARY KEY,
        recipe_version_id INTEGER NOT NULL REFERENCES recipe_versions(id),
        requested_trials INTEGER NOT NULL,
        started_utc TEXT NOT NULL,
        ended_utc TEXT,
        end_reason TEXT
      );
      CREATE TABLE trials (
        id INTEGER PRIMARY KEY,
        cycle_id INTEGER REFERENCES cycles(id),
        recipe_version_id INTEGER NOT NULL REFERENCES recipe_versions(id),
        trial_index INTEGER NOT NULL,
        recipe_name TEXT NOT NULL,
        strategy TEXT NOT NULL,
        product TEXT NOT NULL,
        started_utc TEXT NOT NULL,
        ended_utc TEXT,
        state TEXT NOT NULL CHECK (state IN ('running', 'completed', 'aborted')),
        outcome TEXT CHECK (outcome IN ('S', 'FL', 'FM', 'FML', 'aborted')),
        reason TEXT,
        confidence REAL,
        failed_cup INTEGER,
        duration_s REAL,
        expected_mass_kg REAL,
        plan_json TEXT,
        analytics_json TEXT
      );
      CREATE INDEX trials_by_time ON trials (started_utc, id);
      CREATE INDEX trials_by_outcome ON trials (outcome, id);
      CREATE TABLE traces (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        cup INTEGER NOT NULL,
        sample_rate_hz REAL NOT NULL,
        start_s REAL NOT NULL,
        encoding TEXT NOT NULL,
        samples BLOB NOT NULL,
        PRIMARY KEY (trial_id, cup)
      );
      CREATE TABLE events (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        phase TEXT NOT NULL,
        start_s REAL NOT NULL,
        end_s REAL NOT NULL
      );
      CREATE INDEX events_by_trial ON events (trial_id);
      )sql",
      // 1 -> 2: outcome counts kept beside the trials, so that the failure-rate
      // table reads a few hundred rows instead of every trial.
      R"sql(
      CREATE TABLE outcome_counts (
        day TEXT NOT NULL,
        recipe_name TEXT NOT NULL,
        strategy TEXT NOT NULL,
        product TEXT NOT NULL,
        outcome TEXT NOT NULL,
        n INTEGER NOT NULL,
        PRIMARY KEY (day, recipe_name, strategy, product, outcome)
      ) WITHOUT ROWID;
      INSERT INTO outcome_counts
        SELECT substr(started_utc, 1, 10), recipe_name, strategy, product, outcome, count(*)
        FROM trials WHERE state = 'completed' GROUP BY 1, 2, 3, 4, 5;
      )sql",
      // 2 -> 3: samples of a running trial, written as they arrive, so that a
      // trial cut short by a crash keeps the traces it had.
      R"sql(
      CREATE TABLE trace_chunks (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        cup INTEGER NOT NULL,
        seq INTEGER NOT NULL,
        first_s REAL NOT NULL,
        last_s REAL NOT NULL,
        samples BLOB NOT NULL,
        PRIMARY KEY (trial_id, cup, seq)
      ) WITHOUT ROWID;
      )sql",
      // 3 -> 4: recipes can be deleted (hidden) without losing the trials that
      // ran them. (This step also made the users, API tokens and audit log;
      // those are the access store's own schema now, access_schema.cpp.)
      R"sql(
      ALTER TABLE recipes ADD COLUMN deleted_utc TEXT;
      CREATE INDEX IF NOT EXISTS trials_by_cycle ON trials (cycle_id);
      )sql",
      // 4 -> 5: a strided preview of the captured cloud (x, y, z as f32le), to
      // draw the plan's top view.
      R"sql(
      ALTER TABLE trials ADD COLUMN cloud_preview BLOB;
      )sql",
      // 5 -> 6: browser sessions; that table is the access store's own schema
      // now (access_schema.cpp), so this step is left empty to keep the numbers.
      R"sql(
      SELECT 1;
      )sql",
      // 6 -> 7: each trial's payload trace (the load cell's reading), so that
      // stored trials can be classified again, and its plan's time.
      R"sql(
      ALTER TABLE trials ADD COLUMN plan_time_s REAL;
      CREATE TABLE payload_traces (
        trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,
        sample_rate_hz REAL NOT NULL,
        start_s REAL NOT NULL,
        encoding TEXT NOT NULL,
        samples BLOB NOT NULL
      );
      )sql",
      // 7 -> 8: why a cycle ended, beside the end_reason code (a cycle the
      // trial writer closes at start says that the server stopped).
      R"sql(
      ALTER TABLE cycles ADD COLUMN end_detail TEXT;
      )sql",
      // 8 -> 9: regrasp. A trial may take several attempts; the trial row, its
      // traces and payload are its final attempt's (its outcome is that
      // attempt's), events carry their attempt, and the attempts given up
      // before have their own rows and traces. Trials stored before took one
      // attempt. The outcome counts are kept per number of attempts, so that
      // the stats give success after 1, 2, 3 attempts without reading trials.
      R"sql(
      ALTER TABLE trials ADD COLUMN attempts INTEGER NOT NULL DEFAULT 1;
      ALTER TABLE events ADD COLUMN attempt INTEGER NOT NULL DEFAULT 1;
      CREATE TABLE attempts (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        attempt INTEGER NOT NULL,
        strategy TEXT NOT NULL,
        start_s REAL NOT NULL,
        end_s REAL NOT NULL,
        failed_cups TEXT NOT NULL,
        attach_vacuum_pa TEXT NOT NULL,
        reason TEXT NOT NULL,
        next_change TEXT NOT NULL,
        plan_json TEXT,
        PRIMARY KEY (trial_id, attempt)
      ) WITHOUT ROWID;
      CREATE TABLE attempt_traces (
        trial_id INTEGER NOT NULL,
        attempt INTEGER NOT NULL,
        cup INTEGER NOT NULL,
        sample_rate_hz REAL NOT NULL,
        start_s REAL NOT NULL,
        encoding TEXT NOT NULL,
        samples BLOB NOT NULL,
        PRIMARY KEY (trial_id, attempt, cup),
        FOREIGN KEY (trial_id, attempt) REFERENCES attempts(trial_id, attempt) ON DELETE CASCADE
      ) WITHOUT ROWID;
      CREATE TABLE outcome_counts_by_attempts (
        day TEXT NOT NULL,
        recipe_name TEXT NOT NULL,
        strategy TEXT NOT NULL,
        product TEXT NOT NULL,
        outcome TEXT NOT NULL,
        attempts INTEGER NOT NULL,
        n INTEGER NOT NULL,
        PRIMARY KEY (day, recipe_name, strategy, product, outcome, attempts)
      ) WITHOUT ROWID;
      INSERT INTO outcome_counts_by_attempts
        SELECT day, recipe_name, strategy, product, outcome, 1, n FROM outcome_counts;
      DROP TABLE outcome_counts;
      ALTER TABLE outcome_counts_by_attempts RENAME TO outcome_counts;
      )sql",
      // 9 -> 10: cell kinds. Every trial has its kind; the trials stored
      // before were the meat cell's. A smart-cup (pcb) trial has its jumps on
      // its row (for listings), its per-trial part, its attempts and its
      // chamber trace in tables of their own; chamber samples of a running
      // trial are kept as they arrive, as the cups' are. A reading that is not
      // a number (SQLite stores NaN as NULL) must not cost the trial its
      // write, hence the nullable REAL columns. The outcome counts
      // are kept per kind, so that the stats filter and group by it.
      R"sql(
      ALTER TABLE trials ADD COLUMN kind TEXT NOT NULL DEFAULT 'meat'
        CHECK (kind IN ('meat', 'pcb'));
      ALTER TABLE trials ADD COLUMN jumps INTEGER;
      CREATE INDEX trials_by_kind ON trials (kind, id);
      CREATE TABLE smart_cup_trials (
        trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,
        station TEXT CHECK (station IN ('table', 'belt')),
        hold_vacuum_pa REAL,
        noise_threshold_pa REAL,
        first_attempt_success INTEGER NOT NULL DEFAULT 0
          CHECK (first_attempt_success IN (0, 1)),
        board_outline_m TEXT NOT NULL DEFAULT '[]',
        first_grasp_x_m REAL,
        first_grasp_y_m REAL
      );
      CREATE TABLE smart_cup_attempts (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        seq INTEGER NOT NULL,
        attempt INTEGER NOT NULL,
        t_s REAL,
        cup_x_m REAL,
        cup_y_m REAL,
        capture_x_m REAL,
        capture_y_m REAL,
        grasp_pa TEXT NOT NULL,
        lifted_pa TEXT NOT NULL,
        direction_x REAL,
        direction_y REAL,
        held INTEGER NOT NULL CHECK (held IN (0, 1)),
        PRIMARY KEY (trial_id, seq)
      ) WITHOUT ROWID;
      CREATE TABLE chamber_traces (
        trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,
        chambers INTEGER NOT NULL,
        start_s REAL NOT NULL,
        sample_rate_hz REAL NOT NULL,
        encoding TEXT NOT NULL,
        t_s BLOB NOT NULL,
        samples BLOB NOT NULL
      );
      CREATE TABLE chamber_chunks (
        trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
        seq INTEGER NOT NULL,
        t_s BLOB NOT NULL,
        samples BLOB NOT NULL,
        PRIMARY KEY (trial_id, seq)
      ) WITHOUT ROWID;
      CREATE TABLE outcome_counts_by_kind (
        day TEXT NOT NULL,
        kind TEXT NOT NULL,
        recipe_name TEXT NOT NULL,
        strategy TEXT NOT NULL,
        product TEXT NOT NULL,
        outcome TEXT NOT NULL,
        attempts INTEGER NOT NULL,
        n INTEGER NOT NULL,
        PRIMARY KEY (day, kind, recipe_name, strategy, product, outcome, attempts)
      ) WITHOUT ROWID;
      INSERT INTO outcome_counts_by_kind
          (day, kind, recipe_name, strategy, product, outcome, attempts, n)
        SELECT day, 'meat', recipe_name, strategy, product, outcome, attempts, n
        FROM outcome_counts;
      DROP TABLE outcome_counts;
      ALTER TABLE outcome_counts_by_kind RENAME TO outcome_counts;
      )sql",
      // 10 -> 11: the food cell. A food trial (a picked product) has its row
      // of measured and executed vectors, imbalance, risk, presence, fingers
      // and grey bounds; the products rejected at the camera or missed by the
      // robot are no trials, but each has a row in food_unpicked, so that the
      // console's counts survive a restart and the Statistics page can set
      // the rejected sizes beside the failures. The trials' kind CHECK admits
      // 'food' (widen_check, after this step's SQL).
      R"sql(
      CREATE TABLE food_trials (
        trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,
        product TEXT NOT NULL,
        product_index INTEGER NOT NULL,
        capture_t_s REAL,
        pick_t_s REAL,
        size_deviation REAL,
        inertia_x_m REAL,
        inertia_y_m REAL,
        inertia_angle_rad REAL,
        planned_x_m REAL,
        planned_y_m REAL,
        planned_angle_rad REAL,
        executed_x_m REAL,
        executed_y_m REAL,
        executed_angle_rad REAL,
        force_x_n REAL,
        force_y_n REAL,
        moment_nm REAL,
        risk_index REAL,
        presence INTEGER NOT NULL CHECK (presence IN (0, 1)),
        transition_end TEXT NOT NULL,
        reason TEXT NOT NULL DEFAULT '',
        fingers TEXT NOT NULL DEFAULT '[]',
        threshold_lower INTEGER,
        threshold_upper INTEGER
      );
      CREATE INDEX food_trials_by_deviation ON food_trials (size_deviation);
      CREATE TABLE food_unpicked (
        id INTEGER PRIMARY KEY,
        cycle_id INTEGER REFERENCES cycles(id),
        recipe_name TEXT NOT NULL,
        product TEXT NOT NULL,
        product_index INTEGER NOT NULL,
        fate TEXT NOT NULL CHECK (fate IN ('rejected_size', 'rejected_risk', 'missed')),
        size_deviation REAL,
        recorded_utc TEXT NOT NULL
      );
      CREATE INDEX food_unpicked_by_cycle ON food_unpicked (cycle_id, fate);
      )sql",
      // 11 -> 12: an infeasible planned grasp is not executed, and the
      // product is counted apart as rejected_infeasible: the unpicked fates'
      // CHECK admits it (widen_check, after this step's empty SQL).
      "",
  };
  return steps;
}

/// SQLite cannot alter a CHECK; loosening one (a value more in the kind's
/// list) does not change what is on disk, so the table's stored SQL is edited
/// in place, as SQLite's ALTER TABLE page describes for removing constraints,
/// and the schema cookie bumped so that every connection reloads it.
void widen_check(SQLite::Database& db, const std::string& table, const std::string& before,
                 const std::string& after) {
  {
    SQLite::Statement read(db, "SELECT sql FROM sqlite_schema WHERE type = 'table' AND name = ?");
    read.bind(1, table);
    if (!read.executeStep() || read.getColumn(0).getString().find(before) == std::string::npos) {
      throw InvalidInput("the " + table + " table's check is not the one its schema made");
    }
  }
  const int cookie = db.execAndGet("PRAGMA schema_version").getInt();
  db.exec("PRAGMA writable_schema = ON");
  SQLite::Statement edit(db,
                         "UPDATE sqlite_schema SET sql = replace(sql, ?, ?) WHERE type = 'table' "
                         "AND name = ?");
  edit.bind(1, before);
  edit.bind(2, after);
  edit.bind(3, table);
  edit.exec();
  db.exec("PRAGMA schema_version = " + std::to_string(cookie + 1));
  db.exec("PRAGMA writable_schema = OFF");
}

}  // namespace

int TrialStore::schema_version() { return db_.execAndGet("PRAGMA user_version").getInt(); }

void TrialStore::migrate() {
  const int current = schema_version();
  if (current > kSchemaVersion) {
    throw InvalidInput("the database has schema version " + std::to_string(current) +
                       ", newer than this pickcell (" + std::to_string(kSchemaVersion) + ")");
  }
  for (int v = current; v < kSchemaVersion; ++v) {
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    db_.exec(migrations()[static_cast<std::size_t>(v)]);
    if (v == 10)
      widen_check(db_, "trials", "CHECK (kind IN ('meat', 'pcb'))",
                  "CHECK (kind IN ('meat', 'pcb', 'food'))");
    if (v == 11)
      widen_check(db_, "food_unpicked",
                  "CHECK (fate IN ('rejected_size', 'rejected_risk', 'missed'))",
                  "CHECK (fate IN ('rejected_size', 'rejected_risk', 'missed', "
                  "'rejected_infeasible'))");
    db_.exec("PRAGMA user_version = " + std::to_string(v + 1));
    transaction.commit();
  }
}

}  // namespace pickcell::db
