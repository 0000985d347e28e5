// TrialStore: the trial queries: listings, one trial, cycles, the failure-rate
// table and the CSV export. Reads only.

#include <SQLiteCpp/Statement.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "food_rows.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/db/trace_blob.hpp"
#include "pickcell/db/trial_store.hpp"
#include "smart_cup_rows.hpp"
#include "statement_cache.hpp"

namespace pickcell::db {
namespace {

std::optional<StoredPayload> read_payload(StatementCache& statements, std::int64_t trial_id) {
  CachedStatement query(
      statements, "SELECT sample_rate_hz, start_s, samples FROM payload_traces WHERE trial_id = ?");
  query.bind(1, trial_id);
  if (!query.executeStep()) return std::nullopt;
  StoredPayload p;
  p.sample_rate_hz = query.getColumn(0).getDouble();
  p.start_s = query.getColumn(1).getDouble();
  p.mass_kg = decode_f32le(query.getColumn(2).getString());
  return p;
}

Phase phase_from_name(const std::string& name) {
  for (Phase p : {Phase::kCapture, Phase::kPlan, Phase::kApproach, Phase::kAttach, Phase::kLift,
                  Phase::kMove, Phase::kPlace, Phase::kRelease, Phase::kReturn}) {
    if (name == to_string(p)) return p;
  }
  return Phase::kCapture;
}

/// The events of one attempt; 0 for every attempt's.
std::vector<PhaseMarker> read_events(StatementCache& statements, std::int64_t trial_id,
                                     int attempt) {
  CachedStatement events(statements,
                         "SELECT phase, start_s, end_s, attempt FROM events WHERE trial_id = ? "
                         "AND (?2 = 0 OR attempt = ?2) ORDER BY start_s");
  events.bind(1, trial_id);
  events.bind(2, attempt);
  std::vector<PhaseMarker> out;
  while (events.executeStep()) {
    PhaseMarker m;
    m.phase = phase_from_name(events.getColumn(0).getString());
    m.start_s = events.getColumn(1).getDouble();
    m.end_s = events.getColumn(2).getDouble();
    m.attempt = events.getColumn(3).getInt();
    out.push_back(m);
  }
  return out;
}

std::vector<StoredTrace> read_traces(SQLite::Statement& traces) {
  std::vector<StoredTrace> out;
  while (traces.executeStep()) {
    StoredTrace t;
    t.cup = traces.getColumn(0).getInt();
    t.sample_rate_hz = traces.getColumn(1).getDouble();
    t.start_s = traces.getColumn(2).getDouble();
    t.vacuum_pa = decode_f32le(traces.getColumn(3).getString());
    out.push_back(std::move(t));
  }
  return out;
}

/// A JSON array of numbers as stored by the trial log; anything else reads as empty.
template <typename T>
std::vector<T> number_list(const std::string& text) {
  const auto parsed = nlohmann::json::parse(text, nullptr, false);
  std::vector<T> out;
  if (!parsed.is_array()) return out;
  for (const auto& v : parsed)
    if (v.is_number()) out.push_back(v.get<T>());
  return out;
}

std::vector<StoredAttempt> read_released_attempts(StatementCache& statements, std::int64_t trial_id,
                                                  TrialTraces with) {
  CachedStatement query(statements,
                        "SELECT attempt, strategy, start_s, end_s, failed_cups, "
                        "attach_vacuum_pa, reason, next_change, coalesce(plan_json, 'null') "
                        "FROM attempts WHERE trial_id = ? ORDER BY attempt");
  query.bind(1, trial_id);
  std::vector<StoredAttempt> out;
  while (query.executeStep()) {
    StoredAttempt a;
    a.attempt = query.getColumn(0).getInt();
    a.strategy = query.getColumn(1).getString();
    a.start_s = query.getColumn(2).getDouble();
    a.end_s = query.getColumn(3).getDouble();
    a.failed_cups = number_list<int>(query.getColumn(4).getString());
    a.attach_vacuum_pa = number_list<double>(query.getColumn(5).getString());
    a.reason = query.getColumn(6).getString();
    a.next_change = query.getColumn(7).getString();
    a.plan_json = query.getColumn(8).getString();
    out.push_back(std::move(a));
  }
  for (StoredAttempt& a : out) {
    a.events = read_events(statements, trial_id, a.attempt);
    if (with == TrialTraces::kSkip) continue;
    CachedStatement traces(statements,
                           "SELECT cup, sample_rate_hz, start_s, samples FROM attempt_traces "
                           "WHERE trial_id = ? AND attempt = ? ORDER BY cup");
    traces.bind(1, trial_id);
    traces.bind(2, a.attempt);
    a.traces = read_traces(traces);
  }
  return out;
}

}  // namespace

double StatsRow::mean_attempts() const {
  long n = 0;
  double sum = 0.0;
  for (const auto& [k, count] : attempts) {
    n += count;
    sum += static_cast<double>(k) * static_cast<double>(count);
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

RateInterval StatsRow::success_within(int k) const {
  long s_within = 0;
  for (const auto& [j, count] : succeeded_after)
    if (j <= k) s_within += count;
  return wilson_interval(s_within, trials);
}

StatsGroup stats_group_from_string(const std::string& text) {
  if (text == "strategy") return StatsGroup::kStrategy;
  if (text == "recipe") return StatsGroup::kRecipe;
  if (text == "product") return StatsGroup::kProduct;
  if (text == "day") return StatsGroup::kDay;
  if (text == "kind") return StatsGroup::kKind;
  throw InvalidInput(
      "group-by must be one of strategy, recipe, product, day, kind, not \"" + text + "\"",
      "group_by");
}

long TrialStore::count_trials(const std::string& state) {
  if (state.empty()) return db_.execAndGet("SELECT count(*) FROM trials").getInt64();
  CachedStatement query(*statements_, "SELECT count(*) FROM trials WHERE state = ?");
  query.bind(1, state);
  query.executeStep();
  return query.getColumn(0).getInt64();
}

std::vector<StatsRow> TrialStore::stats(StatsGroup group, const std::string& from_day,
                                        const std::string& to_day, const std::string& kind) {
  const char* key = group == StatsGroup::kStrategy  ? "strategy"
                    : group == StatsGroup::kRecipe  ? "recipe_name"
                    : group == StatsGroup::kProduct ? "product"
                    : group == StatsGroup::kKind    ? "kind"
                                                    : "day";
  // One row per group, kind and number of attempts, summed into the row of
  // the group and kind: the rates of two cells are never mixed.
  SQLite::Statement query(db_, std::string("SELECT ") + key +
                                   ", kind, attempts, sum(n), sum(n * (outcome = 'S')), "
                                   "sum(n * (outcome = 'FL')), sum(n * (outcome = 'FM')), "
                                   "sum(n * (outcome = 'FML')) "
                                   "FROM outcome_counts WHERE (?1 = '' OR day >= ?1) AND "
                                   "(?2 = '' OR day <= ?2) AND (?3 = '' OR kind = ?3) "
                                   "GROUP BY 1, 2, 3 ORDER BY 1, 2, 3");
  query.bind(1, from_day);
  query.bind(2, to_day);
  query.bind(3, kind);
  std::vector<StatsRow> rows;
  while (query.executeStep()) {
    const std::string row_group = query.getColumn(0).getString();
    const std::string row_kind = query.getColumn(1).getString();
    if (rows.empty() || rows.back().group != row_group || rows.back().kind != row_kind) {
      rows.emplace_back();
      rows.back().group = row_group;
      rows.back().kind = row_kind;
    }
    StatsRow& row = rows.back();
    const int attempts = query.getColumn(2).getInt();
    const long n = query.getColumn(3).getInt64();
    const long s = query.getColumn(4).getInt64();
    row.trials += n;
    row.s += s;
    row.fl += query.getColumn(5).getInt64();
    row.fm += query.getColumn(6).getInt64();
    row.fml += query.getColumn(7).getInt64();
    row.attempts[attempts] += n;
    row.succeeded_after[attempts] += s;
  }
  for (StatsRow& row : rows) {
    row.failure = wilson_interval(row.fl + row.fm + row.fml, row.trials);
    row.fl_rate = wilson_interval(row.fl, row.trials);
    row.fm_rate = wilson_interval(row.fm, row.trials);
    row.fml_rate = wilson_interval(row.fml, row.trials);
  }
  return rows;
}

std::string TrialStore::export_csv() {
  std::ostringstream out;
  out << "id,cycle_id,trial_index,recipe,strategy,product,started_utc,ended_utc,state,outcome,"
         "failed_cup,"
         "confidence,duration_s,expected_mass_kg,reason,attempts,kind,jumps\n";
  CachedStatement query(
      *statements_,
      "SELECT id, cycle_id, trial_index, recipe_name, strategy, product, started_utc, "
      "ended_utc, state, outcome, failed_cup, confidence, duration_s, expected_mass_kg, "
      "reason, attempts, kind, jumps FROM trials ORDER BY id");
  auto quoted = [](std::string text) {
    std::string q = "\"";
    for (char c : text) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  while (query.executeStep()) {
    for (int c = 0; c < 18; ++c) {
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
    "coalesce(duration_s, 0), attempts, kind, jumps";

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
  t.attempts = q.getColumn(12).getInt();
  t.kind = q.getColumn(13).getString();
  if (!q.getColumn(14).isNull()) t.jumps = q.getColumn(14).getInt();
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
  add(filter.kind, " AND kind = ?");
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

std::optional<TrialDetail> TrialStore::trial(std::int64_t id, TrialTraces with) {
  CachedStatement query(*statements_,
                        std::string("SELECT ") + kSummaryColumns +
                            ", coalesce(plan_json, 'null'), coalesce(analytics_json, 'null'), "
                            "cloud_preview, plan_time_s FROM trials WHERE id = ?");
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  TrialDetail detail;
  detail.summary = read_summary(query);
  detail.plan_json = query.getColumn(15).getString();
  detail.analytics_json = query.getColumn(16).getString();
  if (!query.getColumn(17).isNull()) {
    const SQLite::Column blob = query.getColumn(17);
    const std::vector<float> xyz =
        decode_f32le(std::string(static_cast<const char*>(blob.getBlob()), blob.getBytes()));
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
      detail.cloud_preview.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  }
  // A meat trial's own events are its final attempt's (the released ones
  // have theirs); a pcb trial's phases are all the trial's, whichever attempt.
  detail.events =
      read_events(*statements_, id, detail.summary.kind == "pcb" ? 0 : detail.summary.attempts);
  if (with == TrialTraces::kRead) {
    CachedStatement traces(
        *statements_,
        "SELECT cup, sample_rate_hz, start_s, samples FROM traces WHERE trial_id = ? "
        "ORDER BY cup");
    traces.bind(1, id);
    detail.traces = read_traces(traces);
    detail.payload = read_payload(*statements_, id);
  }
  // Only a trial of more than one attempt has attempts released before its
  // final one, and only a pcb trial a smart-cup row: the others' reads are
  // skipped (a plant record is read for every trial a cell makes).
  if (detail.summary.attempts > 1)
    detail.released_attempts = read_released_attempts(*statements_, id, with);
  if (!query.getColumn(18).isNull()) detail.plan_time_s = query.getColumn(18).getDouble();
  if (detail.summary.kind == "pcb") detail.smart_cup = read_smart_cup(*statements_, id, with);
  if (detail.summary.kind == "food") detail.food = read_food(*statements_, id);
  return detail;
}

namespace {

/// The completed trials of one kind within the selection, oldest first.
std::vector<std::int64_t> completed_ids(SQLite::Database& db, const TrialSelection& selection,
                                        const char* kind) {
  SQLite::Statement query(db,
                          "SELECT id FROM trials WHERE state = 'completed' AND kind = ?4 "
                          "AND (?1 = '' OR substr(started_utc, 1, 10) >= ?1) "
                          "AND (?2 = '' OR substr(started_utc, 1, 10) <= ?2) "
                          "AND (?3 = '' OR recipe_name = ?3) ORDER BY id");
  query.bind(1, selection.from_day);
  query.bind(2, selection.to_day);
  query.bind(3, selection.recipe);
  query.bind(4, kind);
  std::vector<std::int64_t> ids;
  while (query.executeStep()) ids.push_back(query.getColumn(0).getInt64());
  return ids;
}

}  // namespace

std::vector<std::int64_t> TrialStore::completed_trial_ids(const TrialSelection& selection) {
  return completed_ids(db_, selection, "meat");
}

std::vector<std::int64_t> TrialStore::completed_smart_cup_trial_ids(
    const TrialSelection& selection) {
  return completed_ids(db_, selection, "pcb");
}

std::optional<StoredSignals> TrialStore::trial_signals(std::int64_t id) {
  const auto detail = trial(id);
  if (!detail) return std::nullopt;
  StoredSignals out;
  out.id = id;
  out.recipe = detail->summary.recipe;
  out.started_utc = detail->summary.started_utc;
  out.outcome = detail->summary.outcome;
  out.reason = detail->summary.reason;
  CachedStatement row(*statements_,
                      "SELECT recipe_version_id, coalesce(expected_mass_kg, 0) FROM trials "
                      "WHERE id = ?");
  row.bind(1, id);
  row.executeStep();
  out.recipe_version_id = row.getColumn(0).getInt64();
  TrialRecord& r = out.record;
  r.index = static_cast<std::uint64_t>(detail->summary.trial_index);
  r.recipe_name = detail->summary.recipe;
  r.end = detail->summary.state == "completed" ? TrialEnd::kCompleted : TrialEnd::kAborted;
  r.kind = cell_kind_from_string(detail->summary.kind);
  if (detail->smart_cup) r.smart_cup = detail->smart_cup->trial;
  r.food = detail->food;
  r.expected_mass_kg = row.getColumn(1).getDouble();
  r.phases = detail->events;
  if (!r.phases.empty()) {
    r.start_s = r.phases.front().start_s;
    r.end_s = r.phases.back().end_s;
  }
  // The cycle's record holds the samples in time order, cups interleaved.
  for (const StoredTrace& t : detail->traces) {
    const double dt = t.sample_rate_hz > 0.0 ? 1.0 / t.sample_rate_hz : 0.0;
    for (std::size_t k = 0; k < t.vacuum_pa.size(); ++k) {
      r.vacuum.push_back({t.start_s + static_cast<double>(k) * dt, static_cast<std::uint8_t>(t.cup),
                          t.vacuum_pa[k]});
    }
  }
  std::stable_sort(r.vacuum.begin(), r.vacuum.end(),
                   [](const VacuumSample& a, const VacuumSample& b) { return a.t_s < b.t_s; });
  if (detail->payload) {
    out.has_payload = true;
    const StoredPayload& p = *detail->payload;
    const double dt = p.sample_rate_hz > 0.0 ? 1.0 / p.sample_rate_hz : 0.0;
    for (std::size_t k = 0; k < p.mass_kg.size(); ++k)
      r.payload.push_back({p.start_s + static_cast<double>(k) * dt, p.mass_kg[k]});
  }
  return out;
}

Recipe TrialStore::recipe_version(std::int64_t version_id) {
  CachedStatement query(*statements_, "SELECT json FROM recipe_versions WHERE id = ?");
  query.bind(1, version_id);
  if (!query.executeStep()) throw NotFound("no recipe version " + std::to_string(version_id));
  const auto json = nlohmann::json::parse(query.getColumn(0).getString(), nullptr, false);
  if (json.is_discarded())
    throw InvalidInput("recipe version " + std::to_string(version_id) + " is not valid JSON");
  return recipe_from_json(json);
}

std::optional<CycleInfo> TrialStore::cycle(std::int64_t id) {
  CachedStatement query(*statements_, R"sql(
    SELECT c.id, r.id, r.name, v.version, c.requested_trials, c.started_utc,
           coalesce(c.ended_utc, ''), coalesce(c.end_reason, ''),
           count(t.id) FILTER (WHERE t.state = 'running'),
           count(t.id) FILTER (WHERE t.state = 'completed'),
           count(t.id) FILTER (WHERE t.state = 'aborted'),
           count(t.id) FILTER (WHERE t.outcome = 'S'),
           count(t.id) FILTER (WHERE t.outcome = 'FL'),
           count(t.id) FILTER (WHERE t.outcome = 'FM'),
           count(t.id) FILTER (WHERE t.outcome = 'FML'),
           coalesce(c.end_detail, '')
    FROM cycles c
    JOIN recipe_versions v ON v.id = c.recipe_version_id
    JOIN recipes r ON r.id = v.recipe_id
    LEFT JOIN trials t ON t.cycle_id = c.id
    WHERE c.id = ? GROUP BY c.id)sql");
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  CycleInfo out;
  out.id = query.getColumn(0).getInt64();
  out.recipe_id = query.getColumn(1).getInt64();
  out.recipe = query.getColumn(2).getString();
  out.recipe_version = query.getColumn(3).getInt();
  out.requested_trials = query.getColumn(4).getInt();
  out.started_utc = query.getColumn(5).getString();
  out.ended_utc = query.getColumn(6).getString();
  out.end_reason = query.getColumn(7).getString();
  out.running = query.getColumn(8).getInt64();
  out.completed = query.getColumn(9).getInt64();
  out.aborted = query.getColumn(10).getInt64();
  out.s = query.getColumn(11).getInt64();
  out.fl = query.getColumn(12).getInt64();
  out.fm = query.getColumn(13).getInt64();
  out.fml = query.getColumn(14).getInt64();
  out.end_detail = query.getColumn(15).getString();
  return out;
}

}  // namespace pickcell::db
