// TrialStore's plant side (issue 14): the state history OEE reads, and the
// outbox the MQTT publisher sends from.

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <algorithm>

#include "pickcell/core/plant/pack_tags.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/trial_store.hpp"
#include "statement_cache.hpp"
#include "trial_store_guarded.hpp"

namespace pickcell::db {
namespace {

// Made when missing at every open, whatever user_version says: they are
// additive, and keeping them out of the numbered steps leaves those to the
// trial schema.
constexpr const char* kPlantTables = R"sql(
  CREATE TABLE IF NOT EXISTS state_history (
    id INTEGER PRIMARY KEY,
    at_utc TEXT NOT NULL,
    state TEXT NOT NULL
  );
  CREATE INDEX IF NOT EXISTS state_history_by_time ON state_history (at_utc, id);
  CREATE TABLE IF NOT EXISTS mqtt_outbox (
    id INTEGER PRIMARY KEY,
    trial_id INTEGER NOT NULL UNIQUE REFERENCES trials(id) ON DELETE CASCADE,
    queued_utc TEXT NOT NULL,
    sent_utc TEXT
  );
  CREATE INDEX IF NOT EXISTS mqtt_outbox_unsent ON mqtt_outbox (id) WHERE sent_utc IS NULL;
)sql";

/// Sent rows kept for a look at what went out; older ones are removed.
constexpr std::int64_t kSentRowsKept = 1000;

std::optional<PackmlState> state_from_name(const std::string& name) {
  for (const PackmlState s : plant::kCellStates)
    if (to_string(s) == name) return s;
  return std::nullopt;
}

std::optional<TrialOutcome> outcome_from_name(const std::string& name) {
  for (const TrialOutcome o : {TrialOutcome::kS, TrialOutcome::kFL, TrialOutcome::kFM,
                               TrialOutcome::kFML, TrialOutcome::kAborted})
    if (to_string(o) == name) return o;
  return std::nullopt;
}

}  // namespace

void TrialStore::ensure_plant_tables() {
  // A read-only file (the CLI on a copy) may lack them: the reads below then
  // find nothing rather than failing the open.
  if (db_.tableExists("state_history") && db_.tableExists("mqtt_outbox")) return;
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  db_.exec(kPlantTables);
  transaction.commit();
}

void TrialStore::record_state(const std::string& at_utc, PackmlState state) {
  guarded("record the state", [&] {
    CachedStatement insert(*statements_, "INSERT INTO state_history (at_utc, state) VALUES (?, ?)");
    insert.bind(1, at_utc);
    insert.bind(2, std::string(to_string(state)));
    insert.exec();
  });
}

std::vector<plant::StateChange> TrialStore::state_changes(plant::UtcMs from, plant::UtcMs to) {
  std::vector<plant::StateChange> out;
  const std::string from_text = plant::format_utc(from), to_text = plant::format_utc(to);
  auto read = [&](SQLite::Statement& q) {
    while (q.executeStep()) {
      const auto when = plant::parse_utc(q.getColumn(0).getString());
      const auto state = state_from_name(q.getColumn(1).getString());
      if (when && state) out.push_back({*when, *state});
    }
  };
  CachedStatement before(*statements_,
                         "SELECT at_utc, state FROM state_history WHERE at_utc < ? "
                         "ORDER BY at_utc DESC, id DESC LIMIT 1");
  before.bind(1, from_text);
  read(before);
  CachedStatement within(*statements_,
                         "SELECT at_utc, state FROM state_history WHERE at_utc >= ? AND "
                         "at_utc < ? ORDER BY at_utc, id");
  within.bind(1, from_text);
  within.bind(2, to_text);
  read(within);
  return out;
}

std::vector<plant::TrialPoint> TrialStore::trial_points(plant::UtcMs from, plant::UtcMs to) {
  // started_utc is indexed; a trial ends within the hour it started.
  CachedStatement q(
      *statements_,
      "SELECT t.ended_utc, t.outcome, json_extract(v.json, '$.rated_picks_per_min') "
      "FROM trials t JOIN recipe_versions v ON v.id = t.recipe_version_id "
      "WHERE t.started_utc >= ? AND t.started_utc < ? AND t.ended_utc >= ? AND t.ended_utc < ? "
      "AND t.state IN ('completed', 'aborted') ORDER BY t.ended_utc, t.id");
  q.bind(1, plant::format_utc(from - 3'600'000));
  q.bind(2, plant::format_utc(to));
  q.bind(3, plant::format_utc(from));
  q.bind(4, plant::format_utc(to));
  const double default_rate = Recipe{}.rated_picks_per_min;  // versions saved before the field
  std::vector<plant::TrialPoint> out;
  while (q.executeStep()) {
    const auto when = plant::parse_utc(q.getColumn(0).getString());
    const auto outcome = outcome_from_name(q.getColumn(1).getString());
    if (!when || !outcome) continue;
    const double rate = q.getColumn(2).isNull() ? default_rate : q.getColumn(2).getDouble();
    out.push_back({*when, *outcome, rate});
  }
  return out;
}

void TrialStore::queue_outbox(std::int64_t trial_id) {
  if (limits_.outbox_max_rows <= 0) return;
  // Counting the unsent rows reads all of them (about 10 ms at 100 000), so
  // it is done once and then only when the bound says full and the
  // publisher may have marked rows sent since.
  if (!outbox_bound_ || *outbox_bound_ >= limits_.outbox_max_rows) {
    const std::int64_t version = data_version();
    if (!outbox_bound_ || version != outbox_counted_at_) {
      outbox_counted_at_ = version;
      outbox_bound_ = outbox_pending_count();
    }
  }
  if (*outbox_bound_ >= limits_.outbox_max_rows) {
    ++outbox_refused_;
    return;
  }
  CachedStatement insert(*statements_,
                         "INSERT OR IGNORE INTO mqtt_outbox (trial_id, queued_utc) VALUES (?, ?)");
  insert.bind(1, trial_id);
  insert.bind(2, utc_now());
  insert.exec();
  ++*outbox_bound_;
}

std::vector<OutboxEntry> TrialStore::outbox_pending(int limit, std::int64_t after_id) {
  CachedStatement q(*statements_,
                    "SELECT id, trial_id FROM mqtt_outbox WHERE sent_utc IS NULL AND id > ? "
                    "ORDER BY id LIMIT ?");
  q.bind(1, after_id);
  q.bind(2, limit);
  std::vector<OutboxEntry> out;
  while (q.executeStep()) out.push_back({q.getColumn(0).getInt64(), q.getColumn(1).getInt64()});
  return out;
}

std::int64_t TrialStore::data_version() {
  if (!data_version_) data_version_.emplace(db_, "PRAGMA data_version");
  // Reset at once: a statement left stepped would hold its read snapshot.
  struct Reset {
    SQLite::Statement& s;
    ~Reset() { s.reset(); }
  } reset{*data_version_};
  data_version_->executeStep();
  return data_version_->getColumn(0).getInt64();
}

void TrialStore::mark_outbox_sent(const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return;
  guarded("mark the outbox rows sent", [&] {
    // Not fsynced (WAL, synchronous NORMAL for this transaction only): a mark
    // lost to a power cut sends its trial again, which the sink drops as a
    // duplicate; an fsync per batch held the publisher up (tens of ms each).
    db_.exec("PRAGMA synchronous = NORMAL");
    struct Restore {
      SQLite::Database& db;
      ~Restore() {
        try {
          db.exec("PRAGMA synchronous = FULL");
        } catch (const SQLite::Exception&) {
        }
      }
    } restore{db_};
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    CachedStatement mark(*statements_, "UPDATE mqtt_outbox SET sent_utc = ? WHERE id = ?");
    const std::string now = utc_now();
    for (const std::int64_t id : ids) {
      mark.bind(1, now);
      mark.bind(2, id);
      mark.exec();
      mark.reset();
    }
    CachedStatement prune(*statements_,
                          "DELETE FROM mqtt_outbox WHERE sent_utc IS NOT NULL AND id < ?");
    prune.bind(1, *std::max_element(ids.begin(), ids.end()) - kSentRowsKept);
    prune.exec();
    transaction.commit();
  });
}

long TrialStore::outbox_pending_count() {
  CachedStatement count(*statements_, "SELECT count(*) FROM mqtt_outbox WHERE sent_utc IS NULL");
  count.executeStep();
  return count.getColumn(0).getInt();
}

}  // namespace pickcell::db
