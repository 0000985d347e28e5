// TrialStore: the trial log, what the trial writer writes: cycles, trials with
// their outcome, traces and events, the samples of a running trial, and the
// recovery of trials a crash left running.

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "cycle_recovery.hpp"
#include "food_rows.hpp"
#include "pickcell/db/trace_blob.hpp"
#include "pickcell/db/trial_store.hpp"
#include "smart_cup_rows.hpp"
#include "sqlite_common.hpp"
#include "statement_cache.hpp"
#include "trial_store_guarded.hpp"

namespace pickcell::db {
namespace {

using json = nlohmann::json;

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

void insert_traces(StatementCache& statements, std::int64_t trial_id,
                   const std::map<int, CupSamples>& cups) {
  CachedStatement trace(
      statements,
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

/// The payload trace, like a cup's: evenly sampled from `start_s`.
void insert_payload(StatementCache& statements, std::int64_t trial_id,
                    const std::vector<PayloadSample>& payload) {
  if (payload.empty()) return;
  CupSamples samples;
  for (const PayloadSample& p : payload) samples.append({p.mass_kg}, p.t_s, p.t_s);
  const std::string blob = encode_f32le(samples.vacuum_pa);
  CachedStatement insert(statements,
                         "INSERT OR REPLACE INTO payload_traces (trial_id, sample_rate_hz, "
                         "start_s, encoding, samples) VALUES (?, ?, ?, ?, ?)");
  insert.bind(1, trial_id);
  insert.bind(2, samples.rate_hz());
  insert.bind(3, samples.first_s);
  insert.bind(4, kTraceEncoding);
  insert.bind(5, blob.data(), static_cast<int>(blob.size()));
  insert.exec();
}

/// An attempt given up before the final one: its row, its traces and events.
void insert_released_attempt(StatementCache& statements, std::int64_t trial_id,
                             const AttemptRecord& a) {
  CachedStatement row(statements,
                      "INSERT OR REPLACE INTO attempts (trial_id, attempt, strategy, start_s, "
                      "end_s, failed_cups, attach_vacuum_pa, reason, next_change, plan_json) "
                      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  row.bind(1, trial_id);
  row.bind(2, a.attempt);
  row.bind(3, std::string(to_string(a.strategy)));
  row.bind(4, a.start_s);
  row.bind(5, a.end_s);
  row.bind(6, json(a.failed_cups).dump());
  json levels = json::array();
  for (const float v : a.attach_vacuum_pa) levels.push_back(static_cast<double>(v));
  row.bind(7, levels.dump());
  row.bind(8, a.reason);
  row.bind(9, a.next_change);
  row.bind(10, a.plan ? plan_to_json(*a.plan).dump() : std::string("null"));
  row.exec();
  CachedStatement trace(statements,
                        "INSERT OR REPLACE INTO attempt_traces (trial_id, attempt, cup, "
                        "sample_rate_hz, start_s, encoding, samples) VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (const auto& [cup, samples] : split_by_cup(a.vacuum)) {
    const std::string blob = encode_f32le(samples.vacuum_pa);
    trace.bind(1, trial_id);
    trace.bind(2, a.attempt);
    trace.bind(3, cup);
    trace.bind(4, samples.rate_hz());
    trace.bind(5, samples.first_s);
    trace.bind(6, kTraceEncoding);
    trace.bind(7, blob.data(), static_cast<int>(blob.size()));
    trace.exec();
    trace.reset();
  }
}

void insert_events(StatementCache& statements, std::int64_t trial_id,
                   const std::vector<PhaseMarker>& phases) {
  CachedStatement event(
      statements,
      "INSERT INTO events (trial_id, phase, start_s, end_s, attempt) VALUES (?, ?, ?, ?, ?)");
  for (const PhaseMarker& m : phases) {
    event.bind(1, trial_id);
    event.bind(2, std::string(to_string(m.phase)));
    event.bind(3, m.start_s);
    event.bind(4, m.end_s);
    event.bind(5, m.attempt);
    event.exec();
    event.reset();
  }
}

constexpr const char* kCountOutcomes =
    "INSERT INTO outcome_counts (day, kind, recipe_name, strategy, product, outcome, attempts, "
    "n) SELECT substr(started_utc, 1, 10), kind, recipe_name, strategy, product, outcome, "
    "attempts, count(*) FROM trials WHERE state = 'completed' GROUP BY 1, 2, 3, 4, 5, 6, 7";

/// The attempts a trial row counts: a pcb trial's smart-cup attempts (its
/// outcome is the last one's), a meat trial's grasps.
int stored_attempts(const TrialRecord& record) {
  if (record.kind == CellKind::kPcb && record.smart_cup)
    return std::max(1, static_cast<int>(record.smart_cup->attempts.size()));
  return record.attempts();
}

}  // namespace

std::int64_t TrialStore::start_cycle(std::int64_t recipe_version_id, int requested_trials) {
  return guarded("start the cycle", [&] {
    CachedStatement insert(*statements_,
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
    CachedStatement update(*statements_,
                           "UPDATE cycles SET ended_utc = ?, end_reason = ? WHERE id = ?");
    update.bind(1, utc_now());
    update.bind(2, reason);
    update.bind(3, cycle_id);
    update.exec();
  });
}

std::int64_t TrialStore::insert_trial_row(std::int64_t cycle_id, std::int64_t recipe_version_id,
                                          const Recipe& recipe, std::uint64_t index,
                                          const std::string& started_utc) {
  CachedStatement insert(
      *statements_,
      "INSERT INTO trials (cycle_id, recipe_version_id, trial_index, recipe_name, "
      "strategy, product, started_utc, state, kind) VALUES (?, ?, ?, ?, ?, ?, ?, 'running', "
      "?)");
  insert.bind(1, cycle_id);
  insert.bind(2, recipe_version_id);
  insert.bind(3, static_cast<std::int64_t>(index));
  insert.bind(4, recipe.name);
  insert.bind(5, strategy_label(recipe));
  insert.bind(6, std::string(to_string(recipe.product)));
  insert.bind(7, started_utc);
  insert.bind(8, std::string(to_string(recipe.kind())));
  insert.exec();
  const std::int64_t id = db_.getLastInsertRowid();
  if (recipe.kind() == CellKind::kPcb) insert_smart_cup_params(*statements_, id, recipe.smart_cup);
  return id;
}

std::int64_t TrialStore::begin_trial(std::int64_t cycle_id, std::int64_t recipe_version_id,
                                     const Recipe& recipe, std::uint64_t index,
                                     const std::string& started_utc) {
  return guarded("start the trial", [&] {
    // One transaction: a crash leaves either no row or the row with its params.
    WriteTransaction transaction(db_, batch_open_);
    const std::int64_t id = insert_trial_row(cycle_id, recipe_version_id, recipe, index,
                                             started_utc.empty() ? utc_now() : started_utc);
    transaction.commit();
    return id;
  });
}

std::int64_t TrialStore::store_trial(std::int64_t cycle_id, std::int64_t recipe_version_id,
                                     const Recipe& recipe, std::uint64_t index,
                                     const std::string& started_utc, const TrialRecord& record,
                                     const Classification& verdict,
                                     const TrialAnalytics& analytics) {
  return guarded("write the trial", [&] {
    WriteTransaction transaction(db_, batch_open_);
    const std::int64_t id =
        insert_trial_row(cycle_id, recipe_version_id, recipe, index, started_utc);
    write_completed_trial(id, record, verdict, analytics);
    transaction.commit();
    return id;
  });
}

void TrialStore::complete_trial(std::int64_t trial_id, const TrialRecord& record,
                                const Classification& verdict, const TrialAnalytics& analytics) {
  guarded("write the trial", [&] {
    WriteTransaction transaction(db_, batch_open_);
    write_completed_trial(trial_id, record, verdict, analytics);
    transaction.commit();
  });
}

void TrialStore::write_completed_trial(std::int64_t trial_id, const TrialRecord& record,
                                       const Classification& verdict,
                                       const TrialAnalytics& analytics) {
  CachedStatement update(
      *statements_,
      "UPDATE trials SET ended_utc = ?, state = ?, outcome = ?, reason = ?, confidence = ?, "
      "failed_cup = ?, duration_s = ?, expected_mass_kg = ?, plan_json = ?, "
      "analytics_json = ?, cloud_preview = ?, plan_time_s = ?, attempts = ?, kind = ?, jumps = ? "
      "WHERE id = ?");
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
  // The analytics are the piston cups' traces': a pcb or food trial has none,
  // and three cups of zeros ("<67 mbar/s") would read as tight seals.
  if (record.kind == CellKind::kMeat) {
    update.bind(10, analytics_json(analytics).dump());
  } else {
    update.bind(10);
  }
  std::vector<float> preview;
  preview.reserve(record.cloud_preview.size() * 3);
  for (const Eigen::Vector3f& p : record.cloud_preview)
    preview.insert(preview.end(), {p.x(), p.y(), p.z()});
  const std::string preview_blob = encode_f32le(preview);
  update.bind(11, preview_blob.data(), static_cast<int>(preview_blob.size()));
  if (record.plan && record.plan->timing.total_ms > 0.0) {
    update.bind(12, record.plan->timing.total_ms / 1000.0);
  } else {
    update.bind(12);
  }
  update.bind(13, stored_attempts(record));
  update.bind(14, std::string(to_string(record.kind)));
  if (record.smart_cup) {
    update.bind(15, record.smart_cup->jumps);
  } else {
    update.bind(15);
  }
  update.bind(16, trial_id);
  update.exec();
  if (!aborted) {
    CachedStatement count(
        *statements_,
        "INSERT INTO outcome_counts (day, kind, recipe_name, strategy, product, outcome, "
        "attempts, n) SELECT substr(started_utc, 1, 10), kind, recipe_name, strategy, "
        "product, outcome, attempts, 1 FROM trials WHERE id = ? ON CONFLICT (day, kind, "
        "recipe_name, strategy, product, outcome, attempts) DO UPDATE SET n = n + 1");
    count.bind(1, trial_id);
    count.exec();
  }

  insert_traces(*statements_, trial_id, split_by_cup(record.vacuum));
  insert_payload(*statements_, trial_id, record.payload);
  // The complete traces replace the chunks written while the trial ran.
  CachedStatement drop_chunks(*statements_, "DELETE FROM trace_chunks WHERE trial_id = ?");
  drop_chunks.bind(1, trial_id);
  drop_chunks.exec();
  insert_events(*statements_, trial_id, record.phases);
  for (const AttemptRecord& a : record.released_attempts) {
    insert_released_attempt(*statements_, trial_id, a);
    insert_events(*statements_, trial_id, a.phases);
  }
  if (record.smart_cup) {
    write_smart_cup(*statements_, trial_id, *record.smart_cup);
  } else {
    // A trial that ended before its smart-cup part was made (no capture)
    // keeps the chamber samples it streamed.
    chamber_chunks_to_trace(*statements_, trial_id);
  }
  if (record.food) write_food(*statements_, trial_id, *record.food);
  queue_outbox(trial_id);  // the MQTT outbox's row commits with the trial, or neither does
}

void TrialStore::begin_batch() {
  guarded("start writing", [&] { db_.exec("BEGIN IMMEDIATE"); });
  batch_open_ = true;
  outbox_refused_before_batch_ = outbox_refused_;
}

void TrialStore::commit_batch() {
  guarded("write the queued trials", [&] { db_.exec("COMMIT"); });
  batch_open_ = false;
}

void TrialStore::rollback_batch() noexcept {
  batch_open_ = false;
  outbox_refused_ = outbox_refused_before_batch_;  // the writes are done again
  outbox_bound_.reset();                           // it counted the batch's rows
  // Some failures (a full disk) have SQLite end the transaction itself.
  if (sqlite3_get_autocommit(db_.getHandle()) == 0) db_.tryExec("ROLLBACK");
}

TrialStore::ReadTransaction::ReadTransaction(TrialStore& store) : store_(store) {
  store_.guarded("start reading", [&] { store_.db_.exec("BEGIN DEFERRED"); });
}

TrialStore::ReadTransaction::~ReadTransaction() {
  // Nothing was written: ending it cannot fail in a way that loses anything.
  if (sqlite3_get_autocommit(store_.db_.getHandle()) == 0) store_.db_.tryExec("COMMIT");
}

void TrialStore::rebuild_outcome_counts() {
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  db_.exec("DELETE FROM outcome_counts");
  db_.exec(kCountOutcomes);
  transaction.commit();
}

void TrialStore::write_reclassified(const std::vector<Reclassified>& verdicts) {
  guarded("write the new classifications", [&] {
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    CachedStatement update(*statements_,
                           "UPDATE trials SET outcome = ?, reason = ?, confidence = ?, "
                           "failed_cup = ? WHERE id = ? AND state = 'completed'");
    for (const Reclassified& r : verdicts) {
      update.bind(1, std::string(to_string(r.verdict.outcome)));
      update.bind(2, r.verdict.reason);
      update.bind(3, r.verdict.confidence);
      if (r.verdict.cup >= 0) {
        update.bind(4, r.verdict.cup);
      } else {
        update.bind(4);
      }
      update.bind(5, r.id);
      update.exec();
      update.reset();
    }
    // The counts follow the trials in the same transaction.
    db_.exec("DELETE FROM outcome_counts");
    db_.exec(kCountOutcomes);
    transaction.commit();
  });
}

void TrialStore::append_samples(std::int64_t trial_id, const std::vector<VacuumSample>& samples) {
  guarded("write samples", [&] {
    const std::map<int, CupSamples> cups = split_by_cup(samples);
    WriteTransaction transaction(db_, batch_open_);
    CachedStatement insert(
        *statements_,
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

void TrialStore::append_chamber_samples(std::int64_t trial_id,
                                        const std::vector<pcb::ChamberSample>& samples) {
  guarded("write chamber samples", [&] {
    WriteTransaction transaction(db_, batch_open_);
    append_chamber_chunk(*statements_, trial_id, samples);
    transaction.commit();
  });
}

int TrialStore::abort_interrupted_trials() {
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  // Keep what a cut-short trial had: its chunks become its traces.
  CachedStatement running(*statements_, "SELECT id FROM trials WHERE state = 'running'");
  std::vector<std::int64_t> ids;
  while (running.executeStep()) ids.push_back(running.getColumn(0).getInt64());
  for (const std::int64_t id : ids) {
    CachedStatement chunks(
        *statements_,
        "SELECT cup, first_s, last_s, samples FROM trace_chunks WHERE trial_id = ? "
        "ORDER BY cup, seq");
    chunks.bind(1, id);
    std::map<int, CupSamples> cups;
    while (chunks.executeStep()) {
      cups[chunks.getColumn(0).getInt()].append(decode_f32le(chunks.getColumn(3).getString()),
                                                chunks.getColumn(1).getDouble(),
                                                chunks.getColumn(2).getDouble());
    }
    insert_traces(*statements_, id, cups);
    chamber_chunks_to_trace(*statements_, id);  // a pcb trial's chamber samples, likewise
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

}  // namespace pickcell::db
