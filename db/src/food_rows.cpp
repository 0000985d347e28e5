// The food cell's rows: food_trials beside each food trial, food_unpicked for
// the products that were not picked, and the counts and bins read from them.

#include "food_rows.hpp"

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "nullable_numbers.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/trial_store.hpp"
#include "statement_cache.hpp"
#include "trial_store_guarded.hpp"

namespace pickcell::db {
namespace {

using json = nlohmann::json;

/// [[reach_m, d_r_m, dtheta_c_rad] x 3]
std::string fingers_text(const std::array<FoodFingerRecord, 3>& fingers) {
  json out = json::array();
  for (const FoodFingerRecord& f : fingers)
    out.push_back({number(f.reach_m), number(f.d_r_m), number(f.dtheta_c_rad)});
  return out.dump();
}

std::array<FoodFingerRecord, 3> fingers_of(const std::string& text) {
  std::array<FoodFingerRecord, 3> out{};
  const json parsed = json::parse(text, nullptr, false);
  if (!parsed.is_array()) return out;
  for (std::size_t i = 0; i < out.size() && i < parsed.size(); ++i) {
    const json& f = parsed[i];
    if (!f.is_array() || f.size() != 3) continue;
    out[i] = {number_of(f[0]), number_of(f[1]), number_of(f[2])};
  }
  return out;
}

void bind_vector(SQLite::Statement& s, int first, const FoodVector& v) {
  bind_real(s, first, v.origin_m.x());
  bind_real(s, first + 1, v.origin_m.y());
  bind_real(s, first + 2, v.angle_rad);
}

FoodVector vector_of(SQLite::Statement& s, int first) {
  return {Vec2(real_or_nan(s.getColumn(first)), real_or_nan(s.getColumn(first + 1))),
          real_or_nan(s.getColumn(first + 2))};
}

void bind_bound(SQLite::Statement& s, int index, const std::optional<int>& bound) {
  if (bound) {
    s.bind(index, *bound);
  } else {
    s.bind(index);
  }
}

}  // namespace

std::string_view to_string(FoodUnpickedFate fate) {
  switch (fate) {
    case FoodUnpickedFate::kRejectedSize:
      return "rejected_size";
    case FoodUnpickedFate::kRejectedInfeasible:
      return "rejected_infeasible";
    case FoodUnpickedFate::kRejectedRisk:
      return "rejected_risk";
    case FoodUnpickedFate::kMissed:
      return "missed";
  }
  return "missed";
}

void write_food(StatementCache& statements, std::int64_t trial_id, const FoodTrialRecord& f) {
  CachedStatement row(
      statements,
      "INSERT OR REPLACE INTO food_trials (trial_id, product, product_index, capture_t_s, "
      "pick_t_s, size_deviation, inertia_x_m, inertia_y_m, inertia_angle_rad, planned_x_m, "
      "planned_y_m, planned_angle_rad, executed_x_m, executed_y_m, executed_angle_rad, "
      "force_x_n, force_y_n, moment_nm, risk_index, presence, transition_end, reason, fingers, "
      "threshold_lower, threshold_upper) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?)");
  row.bind(1, trial_id);
  row.bind(2, f.product);
  row.bind(3, f.product_index);
  bind_real(row, 4, f.capture_t_s);
  bind_real(row, 5, f.pick_t_s);
  bind_real(row, 6, f.size_deviation);
  bind_vector(row, 7, f.inertia);
  bind_vector(row, 10, f.grasp_planned);
  bind_vector(row, 13, f.grasp_executed);
  bind_real(row, 16, f.force_n.x());
  bind_real(row, 17, f.force_n.y());
  bind_real(row, 18, f.moment_nm);
  bind_real(row, 19, f.risk_index);
  row.bind(20, f.presence ? 1 : 0);
  row.bind(21, f.transition_end);
  row.bind(22, f.reason);
  row.bind(23, fingers_text(f.fingers));
  bind_bound(row, 24, f.threshold_lower);
  bind_bound(row, 25, f.threshold_upper);
  row.exec();
}

std::optional<FoodTrialRecord> read_food(StatementCache& statements, std::int64_t trial_id) {
  CachedStatement row(
      statements,
      "SELECT product, product_index, capture_t_s, pick_t_s, size_deviation, inertia_x_m, "
      "inertia_y_m, inertia_angle_rad, planned_x_m, planned_y_m, planned_angle_rad, "
      "executed_x_m, executed_y_m, executed_angle_rad, force_x_n, force_y_n, moment_nm, "
      "risk_index, presence, transition_end, reason, fingers, threshold_lower, threshold_upper "
      "FROM food_trials WHERE trial_id = ?");
  row.bind(1, trial_id);
  if (!row.executeStep()) return std::nullopt;
  FoodTrialRecord f;
  f.product = row.getColumn(0).getString();
  f.product_index = row.getColumn(1).getInt();
  f.capture_t_s = real_or_nan(row.getColumn(2));
  f.pick_t_s = real_or_nan(row.getColumn(3));
  f.size_deviation = real_or_nan(row.getColumn(4));
  f.inertia = vector_of(row, 5);
  f.grasp_planned = vector_of(row, 8);
  f.grasp_executed = vector_of(row, 11);
  f.force_n = Vec2(real_or_nan(row.getColumn(14)), real_or_nan(row.getColumn(15)));
  f.moment_nm = real_or_nan(row.getColumn(16));
  f.risk_index = real_or_nan(row.getColumn(17));
  f.presence = row.getColumn(18).getInt() != 0;
  f.transition_end = row.getColumn(19).getString();
  f.reason = row.getColumn(20).getString();
  f.fingers = fingers_of(row.getColumn(21).getString());
  if (!row.getColumn(22).isNull()) f.threshold_lower = row.getColumn(22).getInt();
  if (!row.getColumn(23).isNull()) f.threshold_upper = row.getColumn(23).getInt();
  return f;
}

void TrialStore::add_food_unpicked(std::int64_t cycle_id, const FoodUnpicked& p) {
  guarded("count the product", [&] {
    CachedStatement insert(*statements_,
                           "INSERT INTO food_unpicked (cycle_id, recipe_name, product, "
                           "product_index, fate, size_deviation, recorded_utc) VALUES (?, ?, "
                           "?, ?, ?, ?, ?)");
    if (cycle_id > 0) {
      insert.bind(1, cycle_id);
    } else {
      insert.bind(1);
    }
    insert.bind(2, p.recipe);
    insert.bind(3, p.product);
    insert.bind(4, p.product_index);
    insert.bind(5, std::string(to_string(p.fate)));
    bind_real(insert, 6, p.size_deviation);
    insert.bind(7, utc_now());
    insert.exec();
  });
}

FoodCounts TrialStore::food_counts(std::int64_t cycle_id) {
  FoodCounts out;
  CachedStatement trials(*statements_,
                         "SELECT outcome, count(*) FROM trials WHERE kind = 'food' AND state = "
                         "'completed' AND (?1 = 0 OR cycle_id = ?1) GROUP BY outcome");
  trials.bind(1, cycle_id);
  while (trials.executeStep()) {
    const std::string outcome = trials.getColumn(0).getString();
    const long n = trials.getColumn(1).getInt64();
    out.trials += n;
    if (outcome == "S") out.held += n;
    if (outcome == "FL") out.failed += n;
  }
  CachedStatement unpicked(*statements_,
                           "SELECT fate, count(*) FROM food_unpicked WHERE (?1 = 0 OR "
                           "cycle_id = ?1) GROUP BY fate");
  unpicked.bind(1, cycle_id);
  while (unpicked.executeStep()) {
    const std::string fate = unpicked.getColumn(0).getString();
    const long n = unpicked.getColumn(1).getInt64();
    if (fate == "rejected_size") out.rejected_size = n;
    if (fate == "rejected_infeasible") out.rejected_infeasible = n;
    if (fate == "rejected_risk") out.rejected_risk = n;
    if (fate == "missed") out.missed = n;
  }
  return out;
}

std::vector<FoodDeviationBin> TrialStore::food_size_deviation(const FoodDeviationQuery& q) {
  if (!(q.bin_width > 0.0) || !(q.max > 0.0) || q.max / q.bin_width > 1000.0)
    throw InvalidInput("bins must be 1 to 1000 of a positive width", "/bin_width");
  const int bins = static_cast<int>(std::ceil(q.max / q.bin_width - 1e-9));
  std::vector<FoodDeviationBin> out(static_cast<std::size_t>(bins));
  for (int i = 0; i < bins; ++i) {
    out[i].lo = i * q.bin_width;
    out[i].hi = i + 1 == bins ? std::numeric_limits<double>::infinity() : (i + 1) * q.bin_width;
  }
  // The bin index in SQL: one row per bin, not per trial.
  CachedStatement picked(
      *statements_,
      "SELECT min(CAST(f.size_deviation / ?1 AS INTEGER), ?2 - 1), count(*), "
      "sum(t.outcome = 'FL') FROM food_trials f JOIN trials t ON t.id = f.trial_id WHERE "
      "t.state = 'completed' AND f.size_deviation IS NOT NULL AND (?3 = '' OR t.recipe_name = "
      "?3) GROUP BY 1");
  picked.bind(1, q.bin_width);
  picked.bind(2, bins);
  picked.bind(3, q.recipe);
  while (picked.executeStep()) {
    const int i = picked.getColumn(0).getInt();
    if (i < 0 || i >= bins) continue;
    out[i].trials = picked.getColumn(1).getInt64();
    out[i].failed = picked.getColumn(2).getInt64();
  }
  CachedStatement rejected(
      *statements_,
      "SELECT min(CAST(size_deviation / ?1 AS INTEGER), ?2 - 1), count(*) FROM food_unpicked "
      "WHERE fate = 'rejected_size' AND size_deviation IS NOT NULL AND (?3 = '' OR recipe_name = "
      "?3) GROUP BY 1");
  rejected.bind(1, q.bin_width);
  rejected.bind(2, bins);
  rejected.bind(3, q.recipe);
  while (rejected.executeStep()) {
    const int i = rejected.getColumn(0).getInt();
    if (i < 0 || i >= bins) continue;
    out[i].rejected = rejected.getColumn(1).getInt64();
  }
  return out;
}

}  // namespace pickcell::db
