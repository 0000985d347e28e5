// The food rows (v11): a food trial's row round-trips every field, a reading
// that is not a number costs it nothing, the writer classifies it by the
// presence signal, products not picked are counted, the size-deviation bins
// count from the rows, and a version-10 file migrates and takes food trials.

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pcb_trial_records.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "schema_downgrade.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

class FoodTrialStoreTest : public test::TempDirTest {};

Recipe burger() { return *food::food_recipe("burger-belt-one"); }

/// A food trial's record with distinct values in every field.
TrialRecord food_record(std::uint64_t index, bool presence, double deviation) {
  TrialRecord r;
  r.index = index;
  r.kind = CellKind::kFood;
  r.recipe_name = "burger-belt-one";
  r.start_s = 1.0 + index;
  r.end_s = 3.5 + index;
  r.phases = {{Phase::kCapture, r.start_s, r.start_s, 1}, {Phase::kAttach, r.end_s, r.end_s, 1}};
  FoodTrialRecord f;
  f.product = "burger";
  f.product_index = static_cast<int>(2 * index + 1);
  f.capture_t_s = r.start_s;
  f.pick_t_s = r.end_s;
  f.size_deviation = deviation;
  f.inertia = {Vec2(0.011, -0.023), 1.234};
  f.grasp_planned = {Vec2(0.012, -0.021), 2.805};
  f.grasp_executed = {Vec2(0.512, -0.0211), 2.806};
  f.force_n = Vec2(-0.31, 2.27);
  f.moment_nm = 0.0042;
  f.risk_index = 0.61;
  f.presence = presence;
  f.transition_end = presence ? "held" : "slipped_out";
  f.reason = presence ? "" : "finger 2 left its cone";
  f.fingers = {{{0.035, 0.001, 0.1}, {0.036, 0.002, -0.2}, {0.034, -0.001, 0.3}}};
  f.threshold_lower = 12;
  f.threshold_upper = 141;
  r.food = f;
  return r;
}

void expect_same_vector(const FoodVector& read, const FoodVector& written) {
  EXPECT_EQ(read.origin_m.x(), written.origin_m.x());
  EXPECT_EQ(read.origin_m.y(), written.origin_m.y());
  EXPECT_EQ(read.angle_rad, written.angle_rad);
}

TEST_F(FoodTrialStoreTest, AFoodTrialRoundTripsEveryField) {
  db::TrialStore store(file("t.db"));
  const auto version = store.save_recipe(burger());
  const auto cycle = store.start_cycle(version, 1);
  const auto id = store.begin_trial(cycle, version, burger(), 0);
  const TrialRecord written = food_record(0, false, 0.043);
  Classification verdict;
  verdict.outcome = TrialOutcome::kFL;
  store.complete_trial(id, written, verdict, {});
  const auto detail = store.trial(id);
  ASSERT_TRUE(detail && detail->food);
  EXPECT_EQ(detail->summary.kind, "food");
  // No piston cups, so no cup analytics (not three cups of zeros).
  EXPECT_EQ(detail->analytics_json, "null");
  const FoodTrialRecord& r = *detail->food;
  const FoodTrialRecord& w = *written.food;
  EXPECT_EQ(r.product, w.product);
  EXPECT_EQ(r.product_index, w.product_index);
  EXPECT_EQ(r.capture_t_s, w.capture_t_s);
  EXPECT_EQ(r.pick_t_s, w.pick_t_s);
  EXPECT_EQ(r.size_deviation, w.size_deviation);
  expect_same_vector(r.inertia, w.inertia);
  expect_same_vector(r.grasp_planned, w.grasp_planned);
  expect_same_vector(r.grasp_executed, w.grasp_executed);
  EXPECT_EQ(r.force_n.x(), w.force_n.x());
  EXPECT_EQ(r.force_n.y(), w.force_n.y());
  EXPECT_EQ(r.moment_nm, w.moment_nm);
  EXPECT_EQ(r.risk_index, w.risk_index);
  EXPECT_EQ(r.presence, w.presence);
  EXPECT_EQ(r.transition_end, w.transition_end);
  EXPECT_EQ(r.reason, w.reason);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.fingers[k].reach_m, w.fingers[k].reach_m);
    EXPECT_EQ(r.fingers[k].d_r_m, w.fingers[k].d_r_m);
    EXPECT_EQ(r.fingers[k].dtheta_c_rad, w.fingers[k].dtheta_c_rad);
  }
  EXPECT_EQ(r.threshold_lower, w.threshold_lower);
  EXPECT_EQ(r.threshold_upper, w.threshold_upper);
  // Reclassification reads the same record back.
  const auto signals = store.trial_signals(id);
  ASSERT_TRUE(signals && signals->record.food);
  EXPECT_EQ(signals->record.kind, CellKind::kFood);
}

TEST_F(FoodTrialStoreTest, AReadingThatIsNotANumberDoesNotCostTheTrialItsWrite) {
  db::TrialStore store(file("t.db"));
  const auto version = store.save_recipe(burger());
  const auto id = store.begin_trial(store.start_cycle(version, 1), version, burger(), 0);
  TrialRecord written = food_record(0, true, 0.01);
  written.food->moment_nm = std::numeric_limits<double>::quiet_NaN();
  written.food->fingers[1].d_r_m = std::numeric_limits<double>::infinity();
  written.food->threshold_lower.reset();
  store.complete_trial(id, written, {}, {});
  const auto detail = store.trial(id);
  ASSERT_TRUE(detail && detail->food);
  EXPECT_TRUE(std::isnan(detail->food->moment_nm));
  EXPECT_TRUE(std::isnan(detail->food->fingers[1].d_r_m));
  EXPECT_EQ(detail->food->fingers[0].d_r_m, 0.001);
  EXPECT_FALSE(detail->food->threshold_lower);
  EXPECT_EQ(detail->food->threshold_upper, 141);
}

TEST_F(FoodTrialStoreTest, TheWriterClassifiesByPresenceAndCountsProductsNotPicked) {
  {
    db::TrialWriter writer(file("t.db"));
    writer.begin_cycle(burger(), 3).get();
    writer.on_phase(0, {Phase::kCapture, 1.0, 1.0, 1});
    writer.on_trial(food_record(0, true, 0.02));
    writer.on_food_unpicked(
        {"burger-belt-one", "burger", 2, db::FoodUnpickedFate::kRejectedSize, 0.091});
    writer.on_food_unpicked({"burger-belt-one", "burger", 3, db::FoodUnpickedFate::kMissed, 0.012});
    writer.on_phase(1, {Phase::kCapture, 2.0, 2.0, 1});
    writer.on_trial(food_record(1, false, 0.035));
    writer.on_food_unpicked(
        {"burger-belt-one", "burger", 5, db::FoodUnpickedFate::kRejectedRisk, 0.03});
    writer.on_food_unpicked(
        {"burger-belt-one", "burger", 6, db::FoodUnpickedFate::kRejectedInfeasible, 0.05});
    writer.flush();
    EXPECT_EQ(writer.write_errors(), 0u) << writer.last_error();
  }
  db::TrialStore store(file("t.db"));
  const db::FoodCounts c = store.food_counts();
  EXPECT_EQ(c.trials, 2);
  EXPECT_EQ(c.held, 1);
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.rejected_size, 1);
  EXPECT_EQ(c.rejected_risk, 1);
  EXPECT_EQ(c.rejected_infeasible, 1);
  EXPECT_EQ(c.rejected(), 3);
  EXPECT_EQ(c.missed, 1);
  EXPECT_EQ(store.food_counts(99).trials, 0);  // another cycle's
  const auto page = store.list_trials({}, std::nullopt, 10);
  ASSERT_EQ(page.trials.size(), 2u);
  EXPECT_EQ(page.trials[0].outcome, "FL");  // newest first
  EXPECT_NE(page.trials[0].reason.find("slipped_out"), std::string::npos);
  EXPECT_EQ(page.trials[1].outcome, "S");
  const auto rows = store.stats(db::StatsGroup::kKind, "", "", "food");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].kind, "food");
  EXPECT_EQ(rows[0].s, 1);
  EXPECT_EQ(rows[0].fl, 1);

  db::FoodDeviationQuery q;
  q.bin_width = 0.02;
  q.max = 0.08;
  const auto bins = store.food_size_deviation(q);
  ASSERT_EQ(bins.size(), 4u);
  // 0.02 is the second bin's lower edge, 0.035 in it too; 0.091 is past max: the last bin.
  EXPECT_EQ(bins[0].trials, 0);
  EXPECT_EQ(bins[1].trials, 2);
  EXPECT_EQ(bins[1].failed, 1);
  EXPECT_EQ(bins[3].rejected, 1);
  EXPECT_TRUE(std::isinf(bins[3].hi));
  q.recipe = "another";
  EXPECT_EQ(store.food_size_deviation(q)[1].trials, 0);
  q.bin_width = 0.0;
  EXPECT_THROW(store.food_size_deviation(q), InvalidInput);
}

TEST_F(FoodTrialStoreTest, AVersionTenFileMigratesAndTakesFoodTrials) {
  {
    db::TrialStore current(file("v10.db"));
    const auto version = current.save_recipe(Recipe{});
    const auto id = current.begin_trial(current.start_cycle(version, 1), version, Recipe{}, 0);
    current.complete_trial(id, test::meat_record(0), {}, {});
    SQLite::Database raw(file("v10.db").string(), SQLite::OPEN_READWRITE);
    test::drop_v11(raw);
    raw.exec("PRAGMA user_version = 10");
    // As schema 10 made it: a food kind is refused.
    EXPECT_THROW(raw.exec("UPDATE trials SET kind = 'food' WHERE id = 1"), SQLite::Exception);
  }
  db::TrialStore upgraded(file("v10.db"));
  EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
  const auto meat = upgraded.trial(1);
  ASSERT_TRUE(meat);
  EXPECT_EQ(meat->summary.kind, "meat");
  EXPECT_FALSE(meat->food);
  const auto version = upgraded.save_recipe(burger());
  const auto id = upgraded.begin_trial(upgraded.start_cycle(version, 1), version, burger(), 0);
  upgraded.complete_trial(id, food_record(0, true, 0.02), {}, {});
  ASSERT_TRUE(upgraded.trial(id)->food);
  // Any other kind is still refused.
  SQLite::Database raw(file("v10.db").string(), SQLite::OPEN_READWRITE);
  EXPECT_THROW(raw.exec("UPDATE trials SET kind = 'soup' WHERE id = 1"), SQLite::Exception);
  EXPECT_EQ(raw.execAndGet("PRAGMA integrity_check").getString(), "ok");
}

TEST_F(FoodTrialStoreTest, AVersionElevenFileMigratesAndTakesInfeasibleRejections) {
  {
    db::TrialStore current(file("v11.db"));
    SQLite::Database raw(file("v11.db").string(), SQLite::OPEN_READWRITE);
    // As schema 11 made food_unpicked: its fates without rejected_infeasible.
    const int cookie = raw.execAndGet("PRAGMA schema_version").getInt();
    raw.exec("PRAGMA writable_schema = ON");
    raw.exec(
        "UPDATE sqlite_schema SET sql = replace(sql, ', ''rejected_infeasible''', '') WHERE "
        "type = 'table' AND name = 'food_unpicked'");
    raw.exec("PRAGMA schema_version = " + std::to_string(cookie + 1));
    raw.exec("PRAGMA writable_schema = OFF");
    raw.exec("PRAGMA user_version = 11");
  }
  const std::string insert =
      "INSERT INTO food_unpicked (recipe_name, product, product_index, fate, recorded_utc) "
      "VALUES ('r', 'burger', 1, ";
  {
    SQLite::Database raw(file("v11.db").string(), SQLite::OPEN_READWRITE);
    EXPECT_THROW(raw.exec(insert + "'rejected_infeasible', 'now')"), SQLite::Exception);
  }
  db::TrialStore upgraded(file("v11.db"));
  EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
  {
    SQLite::Database raw(file("v11.db").string(), SQLite::OPEN_READWRITE);
    raw.exec(insert + "'rejected_infeasible', 'now')");
    // Any other fate is still refused.
    EXPECT_THROW(raw.exec(insert + "'lost', 'now')"), SQLite::Exception);
  }
  EXPECT_EQ(upgraded.food_counts().rejected_infeasible, 1);
}

}  // namespace
}  // namespace pickcell
