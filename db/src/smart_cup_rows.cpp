#include "smart_cup_rows.hpp"

#include <SQLiteCpp/Statement.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "nullable_numbers.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/db/trace_blob.hpp"
#include "statement_cache.hpp"

namespace pickcell::db {
namespace {

using json = nlohmann::json;

constexpr int kChambers = 4;

std::string four(const std::array<double, 4>& pa) {
  json out = json::array();
  for (const double v : pa) out.push_back(number(v));
  return out.dump();
}

std::array<double, 4> four_of(const std::string& text) {
  std::array<double, 4> out;
  out.fill(std::numeric_limits<double>::quiet_NaN());
  const json parsed = json::parse(text, nullptr, false);
  if (!parsed.is_array()) return out;
  for (std::size_t i = 0; i < out.size() && i < parsed.size(); ++i) out[i] = number_of(parsed[i]);
  return out;
}

std::string outline(const std::vector<Vec2>& points) {
  json out = json::array();
  for (const Vec2& p : points) out.push_back({number(p.x()), number(p.y())});
  return out.dump();
}

std::vector<Vec2> outline_of(const std::string& text) {
  std::vector<Vec2> out;
  const json parsed = json::parse(text, nullptr, false);
  if (!parsed.is_array()) return out;
  for (const json& p : parsed)
    if (p.is_array() && p.size() == 2) out.emplace_back(number_of(p[0]), number_of(p[1]));
  return out;
}

/// Times as f64le, the four chambers of each sample in turn as f32le.
std::pair<std::string, std::string> encode_chambers(
    const std::vector<pcb::ChamberSample>& samples) {
  std::vector<double> times;
  std::vector<float> values;
  times.reserve(samples.size());
  values.reserve(samples.size() * kChambers);
  for (const pcb::ChamberSample& s : samples) {
    times.push_back(s.t_s);
    values.insert(values.end(), s.vacuum_pa.begin(), s.vacuum_pa.end());
  }
  return {encode_f64le(times), encode_f32le(values)};
}

/// Appends decoded samples; a pair of blobs that do not match adds nothing.
void decode_chambers(const std::string& t_blob, const std::string& pa_blob,
                     std::vector<pcb::ChamberSample>& out) {
  const std::vector<double> times = decode_f64le(t_blob);
  const std::vector<float> values = decode_f32le(pa_blob);
  if (values.size() != times.size() * kChambers) return;
  for (std::size_t k = 0; k < times.size(); ++k) {
    pcb::ChamberSample s;
    s.t_s = times[k];
    for (int c = 0; c < kChambers; ++c) s.vacuum_pa[c] = values[k * kChambers + c];
    out.push_back(s);
  }
}

std::string blob_of(const SQLite::Column& c) {
  return std::string(static_cast<const char*>(c.getBlob()), static_cast<std::size_t>(c.getBytes()));
}

void insert_chamber_trace(StatementCache& statements, std::int64_t trial_id,
                          const std::vector<pcb::ChamberSample>& samples) {
  CachedStatement drop(statements, "DELETE FROM chamber_traces WHERE trial_id = ?");
  drop.bind(1, trial_id);
  drop.exec();
  if (samples.empty()) return;
  const auto [t_blob, pa_blob] = encode_chambers(samples);
  const double span_s = samples.back().t_s - samples.front().t_s;
  CachedStatement insert(statements,
                         "INSERT INTO chamber_traces (trial_id, chambers, start_s, "
                         "sample_rate_hz, encoding, t_s, samples) VALUES (?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, trial_id);
  insert.bind(2, kChambers);
  bind_real(insert, 3, samples.front().t_s);
  // The mean rate, for SQL readers; the times themselves are in t_s.
  bind_real(insert, 4, samples.size() > 1 && span_s > 0.0 ? (samples.size() - 1) / span_s : 0.0);
  insert.bind(5, kTraceEncoding);
  insert.bind(6, t_blob.data(), static_cast<int>(t_blob.size()));
  insert.bind(7, pa_blob.data(), static_cast<int>(pa_blob.size()));
  insert.exec();
}

}  // namespace

void insert_smart_cup_params(StatementCache& statements, std::int64_t trial_id,
                             const pcb::SmartCupParams& params) {
  CachedStatement insert(statements,
                         "INSERT INTO smart_cup_trials (trial_id, station, hold_vacuum_pa, "
                         "noise_threshold_pa) VALUES (?, ?, ?, ?) ON CONFLICT (trial_id) DO "
                         "UPDATE SET station = excluded.station, hold_vacuum_pa = "
                         "excluded.hold_vacuum_pa, noise_threshold_pa = "
                         "excluded.noise_threshold_pa");
  insert.bind(1, trial_id);
  insert.bind(2, std::string(pcb::to_string(params.station)));
  bind_real(insert, 3, params.hold_vacuum_pa);
  bind_real(insert, 4, params.noise_threshold_pa);
  insert.exec();
}

void write_smart_cup(StatementCache& statements, std::int64_t trial_id,
                     const pcb::SmartCupTrial& trial) {
  CachedStatement row(statements,
                      "INSERT INTO smart_cup_trials (trial_id, first_attempt_success, "
                      "board_outline_m, first_grasp_x_m, first_grasp_y_m) VALUES (?, ?, ?, ?, "
                      "?) ON CONFLICT (trial_id) DO UPDATE SET first_attempt_success = "
                      "excluded.first_attempt_success, board_outline_m = "
                      "excluded.board_outline_m, first_grasp_x_m = excluded.first_grasp_x_m, "
                      "first_grasp_y_m = excluded.first_grasp_y_m");
  row.bind(1, trial_id);
  row.bind(2, trial.first_attempt_success ? 1 : 0);
  row.bind(3, outline(trial.board_outline_m));
  bind_real(row, 4, trial.first_grasp_xy_m.x());
  bind_real(row, 5, trial.first_grasp_xy_m.y());
  row.exec();

  CachedStatement drop(statements, "DELETE FROM smart_cup_attempts WHERE trial_id = ?");
  drop.bind(1, trial_id);
  drop.exec();
  CachedStatement attempt(
      statements,
      "INSERT INTO smart_cup_attempts (trial_id, seq, attempt, t_s, cup_x_m, cup_y_m, "
      "capture_x_m, capture_y_m, grasp_pa, lifted_pa, direction_x, direction_y, held) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  int seq = 0;
  for (const pcb::SmartCupAttempt& a : trial.attempts) {
    attempt.bind(1, trial_id);
    attempt.bind(2, seq++);
    attempt.bind(3, a.attempt);
    bind_real(attempt, 4, a.t_s);
    bind_real(attempt, 5, a.cup_xy_m.x());
    bind_real(attempt, 6, a.cup_xy_m.y());
    bind_real(attempt, 7, a.cup_xy_at_capture_m.x());
    bind_real(attempt, 8, a.cup_xy_at_capture_m.y());
    attempt.bind(9, four(a.grasp_pa));
    attempt.bind(10, four(a.lifted_pa));
    bind_real(attempt, 11, a.direction.x());
    bind_real(attempt, 12, a.direction.y());
    attempt.bind(13, a.held ? 1 : 0);
    attempt.exec();
    attempt.reset();
  }

  insert_chamber_trace(statements, trial_id, trial.chambers);
  // The complete trace replaces the chunks written while the trial ran.
  CachedStatement chunks(statements, "DELETE FROM chamber_chunks WHERE trial_id = ?");
  chunks.bind(1, trial_id);
  chunks.exec();
}

void append_chamber_chunk(StatementCache& statements, std::int64_t trial_id,
                          const std::vector<pcb::ChamberSample>& samples) {
  if (samples.empty()) return;
  const auto [t_blob, pa_blob] = encode_chambers(samples);
  CachedStatement insert(statements,
                         "INSERT INTO chamber_chunks (trial_id, seq, t_s, samples) VALUES (?, "
                         "(SELECT coalesce(max(seq), -1) + 1 FROM chamber_chunks WHERE "
                         "trial_id = ?), ?, ?)");
  insert.bind(1, trial_id);
  insert.bind(2, trial_id);
  insert.bind(3, t_blob.data(), static_cast<int>(t_blob.size()));
  insert.bind(4, pa_blob.data(), static_cast<int>(pa_blob.size()));
  insert.exec();
}

void chamber_chunks_to_trace(StatementCache& statements, std::int64_t trial_id) {
  CachedStatement chunks(statements,
                         "SELECT t_s, samples FROM chamber_chunks WHERE trial_id = ? ORDER BY "
                         "seq");
  chunks.bind(1, trial_id);
  std::vector<pcb::ChamberSample> samples;
  while (chunks.executeStep()) {
    try {
      decode_chambers(blob_of(chunks.getColumn(0)), blob_of(chunks.getColumn(1)), samples);
    } catch (const InvalidInput&) {
      // A torn chunk: keep the others rather than lose the trial's recovery.
    }
  }
  if (samples.empty()) return;
  insert_chamber_trace(statements, trial_id, samples);
  CachedStatement drop(statements, "DELETE FROM chamber_chunks WHERE trial_id = ?");
  drop.bind(1, trial_id);
  drop.exec();
}

std::optional<StoredSmartCup> read_smart_cup(StatementCache& statements, std::int64_t trial_id,
                                             TrialTraces with) {
  CachedStatement row(statements,
                      "SELECT coalesce(s.station, ''), s.hold_vacuum_pa, s.noise_threshold_pa, "
                      "s.first_attempt_success, s.board_outline_m, s.first_grasp_x_m, "
                      "s.first_grasp_y_m, coalesce(t.jumps, 0) FROM smart_cup_trials s JOIN "
                      "trials t ON t.id = s.trial_id WHERE s.trial_id = ?");
  row.bind(1, trial_id);
  if (!row.executeStep()) return std::nullopt;
  StoredSmartCup out;
  out.station = row.getColumn(0).getString();
  if (!row.getColumn(1).isNull()) out.hold_vacuum_pa = row.getColumn(1).getDouble();
  if (!row.getColumn(2).isNull()) out.noise_threshold_pa = row.getColumn(2).getDouble();
  pcb::SmartCupTrial& trial = out.trial;
  trial.first_attempt_success = row.getColumn(3).getInt() != 0;
  trial.board_outline_m = outline_of(row.getColumn(4).getString());
  trial.first_grasp_xy_m = Vec2(real_or_nan(row.getColumn(5)), real_or_nan(row.getColumn(6)));
  trial.jumps = row.getColumn(7).getInt();

  CachedStatement attempts(statements,
                           "SELECT attempt, t_s, cup_x_m, cup_y_m, capture_x_m, capture_y_m, "
                           "grasp_pa, lifted_pa, direction_x, direction_y, held FROM "
                           "smart_cup_attempts WHERE trial_id = ? ORDER BY seq");
  attempts.bind(1, trial_id);
  while (attempts.executeStep()) {
    pcb::SmartCupAttempt a;
    a.attempt = attempts.getColumn(0).getInt();
    a.t_s = real_or_nan(attempts.getColumn(1));
    a.cup_xy_m = Vec2(real_or_nan(attempts.getColumn(2)), real_or_nan(attempts.getColumn(3)));
    a.cup_xy_at_capture_m =
        Vec2(real_or_nan(attempts.getColumn(4)), real_or_nan(attempts.getColumn(5)));
    a.grasp_pa = four_of(attempts.getColumn(6).getString());
    a.lifted_pa = four_of(attempts.getColumn(7).getString());
    a.direction = Vec2(real_or_nan(attempts.getColumn(8)), real_or_nan(attempts.getColumn(9)));
    a.held = attempts.getColumn(10).getInt() != 0;
    trial.attempts.push_back(a);
  }

  if (with == TrialTraces::kSkip) return out;
  CachedStatement trace(statements, "SELECT t_s, samples FROM chamber_traces WHERE trial_id = ?");
  trace.bind(1, trial_id);
  if (trace.executeStep())
    decode_chambers(blob_of(trace.getColumn(0)), blob_of(trace.getColumn(1)), trial.chambers);
  return out;
}

}  // namespace pickcell::db
