#include "pickcell/db/trial_store.hpp"

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <chrono>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "checked_open.hpp"
#include "cycle_recovery.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/db/trace_blob.hpp"
#include "sqlite_common.hpp"
#include "trial_store_guarded.hpp"

namespace pickcell::db {
namespace {

using json = nlohmann::json;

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
      // 3 -> 4: the server's users, API tokens and audit log; recipes can be
      // deleted (hidden) without losing the trials that ran them.
      R"sql(
      ALTER TABLE recipes ADD COLUMN deleted_utc TEXT;
      CREATE INDEX IF NOT EXISTS trials_by_cycle ON trials (cycle_id);
      CREATE TABLE users (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'engineer', 'admin')),
        password_hash TEXT NOT NULL,
        locked INTEGER NOT NULL DEFAULT 0,
        created_utc TEXT NOT NULL,
        changed_utc TEXT NOT NULL
      );
      CREATE TABLE api_tokens (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'engineer', 'admin', 'mes')),
        token_hash BLOB NOT NULL UNIQUE,
        created_utc TEXT NOT NULL,
        revoked_utc TEXT
      );
      CREATE TABLE audit (
        id INTEGER PRIMARY KEY,
        at_utc TEXT NOT NULL,
        actor TEXT NOT NULL,
        action TEXT NOT NULL,
        target TEXT NOT NULL,
        remote TEXT NOT NULL,
        result TEXT NOT NULL
      );
      )sql",
      // 4 -> 5: a strided preview of the captured cloud (x, y, z as f32le), to
      // draw the plan's top view.
      R"sql(
      ALTER TABLE trials ADD COLUMN cloud_preview BLOB;
      )sql",
      // 5 -> 6: browser sessions, so that a server restart does not log the
      // console out. Only a hash of the cookie is kept, as for API tokens.
      R"sql(
      CREATE TABLE sessions (
        id INTEGER PRIMARY KEY,
        secret_hash TEXT NOT NULL UNIQUE,
        user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
        csrf TEXT NOT NULL,
        created_utc TEXT NOT NULL,
        expires_unix_s REAL NOT NULL
      );
      CREATE INDEX sessions_by_user ON sessions (user_id);
      )sql",
      // 6 -> 7: why a cycle ended, beside the end_reason code (a cycle the
      // trial writer closes at start says that the server stopped).
      R"sql(
      ALTER TABLE cycles ADD COLUMN end_detail TEXT;
      )sql",
  };
  return steps;
}

json analytics_json(const TrialAnalytics& analytics) {
  json cups = json::array();
  for (const CupAnalytics& c : analytics.cups) {
    cups.push_back({{"t0_s", c.t0_s ? json(*c.t0_s) : json()},
                    {"t1_s", c.t1_s ? json(*c.t1_s) : json()},
                    {"equilibrium_pa", c.equilibrium_pa},
                    {"leak_mbar_per_s", c.leak_mbar_per_s},
                    {"leakage_class", std::string(to_string(c.leakage))},
                    {"min_during_move_pa", c.min_during_move_pa},
                    {"t1_over_limit", c.t1_over_limit},
                    {"leakage_over_limit", c.leakage_over_limit}});
  }
  return {{"cups", cups}};
}

/// One cup's samples in time order, and the times of the first and last.
struct CupSamples {
  std::vector<float> vacuum_pa;
  double first_s = 0.0;
  double last_s = 0.0;

  void append(const std::vector<float>& values, double first, double last) {
    if (vacuum_pa.empty()) first_s = first;
    vacuum_pa.insert(vacuum_pa.end(), values.begin(), values.end());
    last_s = last;
  }
  double rate_hz() const {
    return vacuum_pa.size() > 1 && last_s > first_s ? (vacuum_pa.size() - 1) / (last_s - first_s)
                                                    : 0.0;
  }
};

std::map<int, CupSamples> split_by_cup(const std::vector<VacuumSample>& samples) {
  std::map<int, CupSamples> cups;
  for (const VacuumSample& s : samples) cups[s.cup].append({s.vacuum_pa}, s.t_s, s.t_s);
  return cups;
}

void insert_traces(SQLite::Database& db, std::int64_t trial_id,
                   const std::map<int, CupSamples>& cups) {
  SQLite::Statement trace(
      db,
      "INSERT OR REPLACE INTO traces (trial_id, cup, sample_rate_hz, start_s, encoding, "
      "samples) VALUES (?, ?, ?, ?, ?, ?)");
  for (const auto& [cup, samples] : cups) {
    const std::string blob = encode_f32le(samples.vacuum_pa);
    trace.bind(1, trial_id);
    trace.bind(2, cup);
    trace.bind(3, samples.rate_hz());
    trace.bind(4, samples.first_s);
    trace.bind(5, kTraceEncoding);
    trace.bind(6, blob.data(), static_cast<int>(blob.size()));
    trace.exec();
    trace.reset();
  }
}

}  // namespace

StatsGroup stats_group_from_string(const std::string& text) {
  if (text == "strategy") return StatsGroup::kStrategy;
  if (text == "recipe") return StatsGroup::kRecipe;
  if (text == "product") return StatsGroup::kProduct;
  if (text == "day") return StatsGroup::kDay;
  throw InvalidInput("group-by \"" + text + "\" is not one of strategy, recipe, product, day",
                     "group_by");
}

TrialStore::TrialStore(const std::filesystem::path& path, StoreLimits limits, Recovery recovery)
    : path_(path.string()), db_(open_checked_database(path)) {
  if (limits.max_size_bytes > 0) {
    const std::int64_t page = db_.execAndGet("PRAGMA page_size").getInt64();
    db_.exec("PRAGMA max_page_count = " +
             std::to_string(std::max<std::int64_t>(1, limits.max_size_bytes / page)));
  }
  guarded("prepare the database", [&] {
    migrate();
    if (recovery == Recovery::kAbortInterrupted) abort_interrupted_trials();
  });
}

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
    db_.exec("PRAGMA user_version = " + std::to_string(v + 1));
    transaction.commit();
  }
}

std::int64_t TrialStore::save_recipe(const Recipe& recipe) {
  return guarded("save the recipe", [&] {
    validate(recipe);
    const std::string text = recipe_to_json(recipe).dump();
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement find(db_, "SELECT id FROM recipes WHERE name = ?");
    find.bind(1, recipe.name);
    std::int64_t recipe_id = 0;
    if (find.executeStep()) {
      recipe_id = find.getColumn(0).getInt64();
      SQLite::Statement restore(db_, "UPDATE recipes SET deleted_utc = NULL WHERE id = ?");
      restore.bind(1, recipe_id);
      restore.exec();
    } else {
      SQLite::Statement insert(db_, "INSERT INTO recipes (name, created_utc) VALUES (?, ?)");
      insert.bind(1, recipe.name);
      insert.bind(2, utc_now());
      insert.exec();
      recipe_id = db_.getLastInsertRowid();
    }
    SQLite::Statement latest(db_,
                             "SELECT id, version, json FROM recipe_versions WHERE recipe_id = ? "
                             "ORDER BY version DESC LIMIT 1");
    latest.bind(1, recipe_id);
    int version = 0;
    if (latest.executeStep()) {
      if (latest.getColumn(2).getString() == text) {
        const std::int64_t id = latest.getColumn(0).getInt64();
        transaction.commit();
        return id;
      }
      version = latest.getColumn(1).getInt();
    }
    SQLite::Statement insert(db_,
                             "INSERT INTO recipe_versions (recipe_id, version, json, created_utc) "
                             "VALUES (?, ?, ?, ?)");
    insert.bind(1, recipe_id);
    insert.bind(2, version + 1);
    insert.bind(3, text);
    insert.bind(4, utc_now());
    insert.exec();
    const std::int64_t id = db_.getLastInsertRowid();
    transaction.commit();
    return id;
  });
}

std::int64_t TrialStore::start_cycle(std::int64_t recipe_version_id, int requested_trials) {
  return guarded("start the cycle", [&] {
    SQLite::Statement insert(
        db_,
        "INSERT INTO cycles (recipe_version_id, requested_trials, started_utc) "
        "VALUES (?, ?, ?)");
    insert.bind(1, recipe_version_id);
    insert.bind(2, requested_trials);
    insert.bind(3, utc_now());
    insert.exec();
    return db_.getLastInsertRowid();
  });
}

void TrialStore::end_cycle(std::int64_t cycle_id, const std::string& reason) {
  guarded("end the cycle", [&] {
    SQLite::Statement update(db_, "UPDATE cycles SET ended_utc = ?, end_reason = ? WHERE id = ?");
    update.bind(1, utc_now());
    update.bind(2, reason);
    update.bind(3, cycle_id);
    update.exec();
  });
}

std::int64_t TrialStore::begin_trial(std::int64_t cycle_id, std::int64_t recipe_version_id,
                                     const Recipe& recipe, std::uint64_t index) {
  return guarded("start the trial", [&] {
    SQLite::Statement insert(
        db_,
        "INSERT INTO trials (cycle_id, recipe_version_id, trial_index, recipe_name, "
        "strategy, product, started_utc, state) VALUES (?, ?, ?, ?, ?, ?, ?, 'running')");
    insert.bind(1, cycle_id);
    insert.bind(2, recipe_version_id);
    insert.bind(3, static_cast<std::int64_t>(index));
    insert.bind(4, recipe.name);
    insert.bind(5, std::string(to_string(recipe.strategy)));
    insert.bind(6, std::string(to_string(recipe.product)));
    insert.bind(7, utc_now());
    insert.exec();
    return db_.getLastInsertRowid();
  });
}

void TrialStore::complete_trial(std::int64_t trial_id, const TrialRecord& record,
                                const Classification& verdict, const TrialAnalytics& analytics) {
  guarded("write the trial", [&] {
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement update(
        db_,
        "UPDATE trials SET ended_utc = ?, state = ?, outcome = ?, reason = ?, confidence = ?, "
        "failed_cup = ?, duration_s = ?, expected_mass_kg = ?, plan_json = ?, "
        "analytics_json = ?, cloud_preview = ? WHERE id = ?");
    const bool aborted = verdict.outcome == TrialOutcome::kAborted;
    update.bind(1, utc_now());
    update.bind(2, aborted ? "aborted" : "completed");
    update.bind(3, std::string(to_string(verdict.outcome)));
    update.bind(4, verdict.reason);
    update.bind(5, verdict.confidence);
    if (verdict.cup >= 0) {
      update.bind(6, verdict.cup);
    } else {
      update.bind(6);
    }
    update.bind(7, record.duration_s());
    update.bind(8, record.expected_mass_kg);
    update.bind(9, record.plan ? plan_to_json(*record.plan).dump() : std::string("null"));
    update.bind(10, analytics_json(analytics).dump());
    std::vector<float> preview;
    preview.reserve(record.cloud_preview.size() * 3);
    for (const Eigen::Vector3f& p : record.cloud_preview)
      preview.insert(preview.end(), {p.x(), p.y(), p.z()});
    const std::string preview_blob = encode_f32le(preview);
    update.bind(11, preview_blob.data(), static_cast<int>(preview_blob.size()));
    update.bind(12, trial_id);
    update.exec();
    if (!aborted) {
      SQLite::Statement count(
          db_,
          "INSERT INTO outcome_counts (day, recipe_name, strategy, product, outcome, n) "
          "SELECT substr(started_utc, 1, 10), recipe_name, strategy, product, outcome, 1 "
          "FROM trials WHERE id = ? "
          "ON CONFLICT (day, recipe_name, strategy, product, outcome) DO UPDATE SET n = n + 1");
      count.bind(1, trial_id);
      count.exec();
    }

    insert_traces(db_, trial_id, split_by_cup(record.vacuum));
    // The complete traces replace the chunks written while the trial ran.
    SQLite::Statement drop_chunks(db_, "DELETE FROM trace_chunks WHERE trial_id = ?");
    drop_chunks.bind(1, trial_id);
    drop_chunks.exec();
    SQLite::Statement event(
        db_, "INSERT INTO events (trial_id, phase, start_s, end_s) VALUES (?, ?, ?, ?)");
    for (const PhaseMarker& m : record.phases) {
      event.bind(1, trial_id);
      event.bind(2, std::string(to_string(m.phase)));
      event.bind(3, m.start_s);
      event.bind(4, m.end_s);
      event.exec();
      event.reset();
    }
    transaction.commit();
  });
}

void TrialStore::rebuild_outcome_counts() {
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  db_.exec("DELETE FROM outcome_counts");
  db_.exec(
      "INSERT INTO outcome_counts SELECT substr(started_utc, 1, 10), recipe_name, strategy, "
      "product, outcome, "
      "count(*) FROM trials WHERE state = 'completed' GROUP BY 1, 2, 3, 4, 5");
  transaction.commit();
}

void TrialStore::append_samples(std::int64_t trial_id, const std::vector<VacuumSample>& samples) {
  guarded("write samples", [&] {
    const std::map<int, CupSamples> cups = split_by_cup(samples);
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement insert(
        db_,
        "INSERT INTO trace_chunks (trial_id, cup, seq, first_s, last_s, samples) VALUES "
        "(?, ?, (SELECT coalesce(max(seq), -1) + 1 FROM trace_chunks WHERE trial_id = ? "
        "AND cup = ?), ?, ?, ?)");
    for (const auto& [cup, c] : cups) {
      const std::string blob = encode_f32le(c.vacuum_pa);
      insert.bind(1, trial_id);
      insert.bind(2, cup);
      insert.bind(3, trial_id);
      insert.bind(4, cup);
      insert.bind(5, c.first_s);
      insert.bind(6, c.last_s);
      insert.bind(7, blob.data(), static_cast<int>(blob.size()));
      insert.exec();
      insert.reset();
    }
    transaction.commit();
  });
}

int TrialStore::abort_interrupted_trials() {
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  // Keep what a cut-short trial had: its chunks become its traces.
  SQLite::Statement running(db_, "SELECT id FROM trials WHERE state = 'running'");
  std::vector<std::int64_t> ids;
  while (running.executeStep()) ids.push_back(running.getColumn(0).getInt64());
  for (const std::int64_t id : ids) {
    SQLite::Statement chunks(
        db_,
        "SELECT cup, first_s, last_s, samples FROM trace_chunks WHERE trial_id = ? "
        "ORDER BY cup, seq");
    chunks.bind(1, id);
    std::map<int, CupSamples> cups;
    while (chunks.executeStep()) {
      cups[chunks.getColumn(0).getInt()].append(decode_f32le(chunks.getColumn(3).getString()),
                                                chunks.getColumn(1).getDouble(),
                                                chunks.getColumn(2).getDouble());
    }
    insert_traces(db_, id, cups);
  }
  db_.exec(
      "DELETE FROM trace_chunks WHERE trial_id IN (SELECT id FROM trials WHERE state = 'running')");
  const int aborted = db_.exec(
      "UPDATE trials SET state = 'aborted', outcome = 'aborted', "
      "reason = 'interrupted: the process ended during the trial' WHERE state = 'running'");
  close_interrupted_cycles(db_);
  transaction.commit();
  return aborted;
}

long TrialStore::count_trials(const std::string& state) {
  if (state.empty()) return db_.execAndGet("SELECT count(*) FROM trials").getInt64();
  SQLite::Statement query(db_, "SELECT count(*) FROM trials WHERE state = ?");
  query.bind(1, state);
  query.executeStep();
  return query.getColumn(0).getInt64();
}

std::vector<StatsRow> TrialStore::stats(StatsGroup group, const std::string& from_day,
                                        const std::string& to_day) {
  const char* key = group == StatsGroup::kStrategy  ? "strategy"
                    : group == StatsGroup::kRecipe  ? "recipe_name"
                    : group == StatsGroup::kProduct ? "product"
                                                    : "day";
  SQLite::Statement query(db_, std::string("SELECT ") + key +
                                   ", sum(n), sum(n * (outcome = 'S')), sum(n * (outcome = 'FL')), "
                                   "sum(n * (outcome = 'FM')), sum(n * (outcome = 'FML')) "
                                   "FROM outcome_counts WHERE (? = '' OR day >= ?) AND "
                                   "(? = '' OR day <= ?) GROUP BY 1 ORDER BY 1");
  query.bind(1, from_day);
  query.bind(2, from_day);
  query.bind(3, to_day);
  query.bind(4, to_day);
  std::vector<StatsRow> rows;
  while (query.executeStep()) {
    StatsRow row;
    row.group = query.getColumn(0).getString();
    row.trials = query.getColumn(1).getInt64();
    row.s = query.getColumn(2).getInt64();
    row.fl = query.getColumn(3).getInt64();
    row.fm = query.getColumn(4).getInt64();
    row.fml = query.getColumn(5).getInt64();
    row.failure = wilson_interval(row.fl + row.fm + row.fml, row.trials);
    row.fl_rate = wilson_interval(row.fl, row.trials);
    row.fm_rate = wilson_interval(row.fm, row.trials);
    row.fml_rate = wilson_interval(row.fml, row.trials);
    rows.push_back(row);
  }
  return rows;
}

std::string TrialStore::export_csv() {
  std::ostringstream out;
  out << "id,cycle_id,trial_index,recipe,strategy,product,started_utc,ended_utc,state,outcome,"
         "failed_cup,"
         "confidence,duration_s,expected_mass_kg,reason\n";
  SQLite::Statement query(
      db_,
      "SELECT id, cycle_id, trial_index, recipe_name, strategy, product, started_utc, "
      "ended_utc, state, outcome, failed_cup, confidence, duration_s, expected_mass_kg, "
      "reason FROM trials ORDER BY id");
  auto quoted = [](std::string text) {
    std::string q = "\"";
    for (char c : text) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  while (query.executeStep()) {
    for (int c = 0; c < 15; ++c) {
      if (c) out << ',';
      const SQLite::Column column = query.getColumn(c);
      if (column.isNull()) continue;
      if (c == 3 || c == 14 || c == 6 || c == 7) {
        out << quoted(column.getString());
      } else {
        out << column.getString();
      }
    }
    out << '\n';
  }
  return out.str();
}

namespace {

constexpr const char* kSummaryColumns =
    "id, coalesce(cycle_id, 0), trial_index, recipe_name, strategy, product, started_utc, "
    "coalesce(ended_utc, ''), state, coalesce(outcome, ''), coalesce(reason, ''), "
    "coalesce(duration_s, 0)";

TrialSummary read_summary(SQLite::Statement& q) {
  TrialSummary t;
  t.id = q.getColumn(0).getInt64();
  t.cycle_id = q.getColumn(1).getInt64();
  t.trial_index = q.getColumn(2).getInt64();
  t.recipe = q.getColumn(3).getString();
  t.strategy = q.getColumn(4).getString();
  t.product = q.getColumn(5).getString();
  t.started_utc = q.getColumn(6).getString();
  t.ended_utc = q.getColumn(7).getString();
  t.state = q.getColumn(8).getString();
  t.outcome = q.getColumn(9).getString();
  t.reason = q.getColumn(10).getString();
  t.duration_s = q.getColumn(11).getDouble();
  return t;
}

}  // namespace

TrialPage TrialStore::list_trials(const TrialFilter& filter, std::optional<std::int64_t> before_id,
                                  int limit) {
  if (limit < 1 || limit > 1000) throw InvalidInput("limit must be 1 to 1000", "limit");
  std::string sql = std::string("SELECT ") + kSummaryColumns + " FROM trials WHERE 1 = 1";
  std::vector<std::string> values;
  auto add = [&](const std::string& value, const char* clause) {
    if (value.empty()) return;
    sql += clause;
    values.push_back(value);
  };
  add(filter.from_utc, " AND started_utc >= ?");
  add(filter.to_utc, " AND started_utc < ?");
  add(filter.recipe, " AND recipe_name = ?");
  add(filter.strategy, " AND strategy = ?");
  add(filter.outcome, " AND outcome = ?");
  if (before_id) sql += " AND id < ?";
  sql += " ORDER BY id DESC LIMIT ?";
  SQLite::Statement query(db_, sql);
  int index = 1;
  for (const std::string& v : values) query.bind(index++, v);
  if (before_id) query.bind(index++, *before_id);
  query.bind(index, limit + 1);  // one more tells whether there is a next page
  TrialPage page;
  while (query.executeStep()) page.trials.push_back(read_summary(query));
  if (static_cast<int>(page.trials.size()) > limit) {
    page.trials.pop_back();
    page.next_before_id = page.trials.back().id;
  }
  return page;
}

std::optional<TrialDetail> TrialStore::trial(std::int64_t id) {
  SQLite::Statement query(db_,
                          std::string("SELECT ") + kSummaryColumns +
                              ", coalesce(plan_json, 'null'), coalesce(analytics_json, 'null'), "
                              "cloud_preview FROM trials WHERE id = ?");
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  TrialDetail detail;
  detail.summary = read_summary(query);
  detail.plan_json = query.getColumn(12).getString();
  detail.analytics_json = query.getColumn(13).getString();
  if (!query.getColumn(14).isNull()) {
    const SQLite::Column blob = query.getColumn(14);
    const std::vector<float> xyz =
        decode_f32le(std::string(static_cast<const char*>(blob.getBlob()), blob.getBytes()));
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
      detail.cloud_preview.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  }
  SQLite::Statement events(
      db_, "SELECT phase, start_s, end_s FROM events WHERE trial_id = ? ORDER BY start_s");
  events.bind(1, id);
  while (events.executeStep()) {
    PhaseMarker m;
    const std::string name = events.getColumn(0).getString();
    for (Phase p : {Phase::kCapture, Phase::kPlan, Phase::kApproach, Phase::kAttach, Phase::kLift,
                    Phase::kMove, Phase::kPlace, Phase::kRelease, Phase::kReturn}) {
      if (name == to_string(p)) m.phase = p;
    }
    m.start_s = events.getColumn(1).getDouble();
    m.end_s = events.getColumn(2).getDouble();
    detail.events.push_back(m);
  }
  SQLite::Statement traces(
      db_,
      "SELECT cup, sample_rate_hz, start_s, samples FROM traces WHERE trial_id = ? "
      "ORDER BY cup");
  traces.bind(1, id);
  while (traces.executeStep()) {
    StoredTrace t;
    t.cup = traces.getColumn(0).getInt();
    t.sample_rate_hz = traces.getColumn(1).getDouble();
    t.start_s = traces.getColumn(2).getDouble();
    t.vacuum_pa = decode_f32le(traces.getColumn(3).getString());
    detail.traces.push_back(std::move(t));
  }
  return detail;
}

}  // namespace pickcell::db
