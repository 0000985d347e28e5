// Cell kinds in the trial store (schema v10): a smart-cup trial's part round
// trips, the writer classifies by kind, listings and stats filter and group by
// kind, a crash keeps a pcb trial, and a v9 file migrates with every row intact.

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>

#include "corrupt_db.hpp"
#include "pcb_trial_records.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"
#include "pickcell/db/store_integrity.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "schema_downgrade.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;

class PcbTrialStoreTest : public test::TempDirTest {};

Classification verdict_of(TrialOutcome outcome, const std::string& reason) {
  Classification v;
  v.outcome = outcome;
  v.reason = reason;
  return v;
}

void expect_same_xy(const Vec2& read, const Vec2& written, const std::string& what) {
  EXPECT_EQ(read.x(), written.x()) << what;
  EXPECT_EQ(read.y(), written.y()) << what;
}

/// Every field of a smart-cup part, exactly (the store keeps doubles as
/// doubles and the chamber floats as floats).
void expect_same_smart_cup(const pcb::SmartCupTrial& read, const pcb::SmartCupTrial& written) {
  EXPECT_EQ(read.jumps, written.jumps);
  EXPECT_EQ(read.first_attempt_success, written.first_attempt_success);
  ASSERT_EQ(read.board_outline_m.size(), written.board_outline_m.size());
  for (std::size_t i = 0; i < read.board_outline_m.size(); ++i)
    expect_same_xy(read.board_outline_m[i], written.board_outline_m[i], "outline");
  expect_same_xy(read.first_grasp_xy_m, written.first_grasp_xy_m, "first grasp");
  ASSERT_EQ(read.attempts.size(), written.attempts.size());
  for (std::size_t i = 0; i < read.attempts.size(); ++i) {
    const pcb::SmartCupAttempt& r = read.attempts[i];
    const pcb::SmartCupAttempt& w = written.attempts[i];
    EXPECT_EQ(r.attempt, w.attempt);
    EXPECT_EQ(r.t_s, w.t_s);
    expect_same_xy(r.cup_xy_m, w.cup_xy_m, "cup");
    expect_same_xy(r.cup_xy_at_capture_m, w.cup_xy_at_capture_m, "cup at capture");
    EXPECT_EQ(r.grasp_pa, w.grasp_pa);
    EXPECT_EQ(r.lifted_pa, w.lifted_pa);
    expect_same_xy(r.direction, w.direction, "direction");
    EXPECT_EQ(r.held, w.held);
  }
  ASSERT_EQ(read.chambers.size(), written.chambers.size());
  for (std::size_t k = 0; k < read.chambers.size(); ++k) {
    EXPECT_EQ(read.chambers[k].t_s, written.chambers[k].t_s) << k;
    EXPECT_EQ(read.chambers[k].vacuum_pa, written.chambers[k].vacuum_pa) << k;
  }
}

TEST_F(PcbTrialStoreTest, APcbTrialRoundTripsEveryField) {
  db::TrialStore store(file("pcb.db"));
  const Recipe recipe = test::pcb_recipe();
  const auto version = store.save_recipe(recipe);
  const auto id = store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
  const TrialRecord record = test::pcb_record(0);
  const Classification verdict = pcb::classify_smart_cup_trial(record, recipe.smart_cup);
  ASSERT_EQ(verdict.outcome, TrialOutcome::kS);
  store.complete_trial(id, record, verdict, {});

  const auto detail = store.trial(id);
  ASSERT_TRUE(detail.has_value());
  EXPECT_EQ(detail->summary.kind, "pcb");
  EXPECT_EQ(detail->summary.strategy, "haptic");
  EXPECT_EQ(detail->summary.product, "pcb_raw");
  EXPECT_EQ(detail->summary.outcome, "S");
  EXPECT_EQ(detail->summary.attempts, 2);
  ASSERT_TRUE(detail->summary.jumps.has_value());
  EXPECT_EQ(*detail->summary.jumps, 1);
  EXPECT_TRUE(detail->traces.empty());  // no piston cups
  ASSERT_EQ(detail->events.size(), record.phases.size());
  ASSERT_TRUE(detail->smart_cup.has_value());
  EXPECT_EQ(detail->smart_cup->station, "table");
  EXPECT_EQ(detail->smart_cup->hold_vacuum_pa, 2000.0);
  EXPECT_EQ(detail->smart_cup->noise_threshold_pa, 10.0);
  expect_same_smart_cup(detail->smart_cup->trial, *record.smart_cup);
  // Read without traces (the plant record): the same part, no chamber trace.
  ASSERT_FALSE(record.smart_cup->chambers.empty());
  const auto bare = store.trial(id, db::TrialTraces::kSkip);
  ASSERT_TRUE(bare.has_value() && bare->smart_cup.has_value());
  EXPECT_TRUE(bare->smart_cup->trial.chambers.empty());
  pcb::SmartCupTrial without_chambers = *record.smart_cup;
  without_chambers.chambers.clear();
  expect_same_smart_cup(bare->smart_cup->trial, without_chambers);
  EXPECT_EQ(bare->events.size(), detail->events.size());
  // The signals a reclassification reads carry the kind and the part too.
  const auto signals = store.trial_signals(id);
  ASSERT_TRUE(signals.has_value());
  EXPECT_EQ(signals->record.kind, CellKind::kPcb);
  ASSERT_TRUE(signals->record.smart_cup.has_value());
  EXPECT_EQ(pcb::classify_smart_cup_trial(signals->record, recipe.smart_cup).outcome,
            TrialOutcome::kS);
  // The meat classifier's reclassification leaves pcb trials alone.
  EXPECT_TRUE(store.completed_trial_ids({}).empty());
  EXPECT_NE(store.export_csv().find(",pcb,1\n"), std::string::npos);
}

TEST_F(PcbTrialStoreTest, AReadingThatIsNotANumberDoesNotCostTheTrialItsWrite) {
  db::TrialStore store(file("nan.db"));
  const Recipe recipe = test::pcb_recipe();
  const auto version = store.save_recipe(recipe);
  const auto id = store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
  TrialRecord record = test::pcb_record(0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  record.smart_cup->attempts[0].lifted_pa[2] = nan;
  record.smart_cup->attempts[0].direction = Vec2(nan, nan);
  record.smart_cup->board_outline_m[1] = Vec2(std::numeric_limits<double>::infinity(), 0.5);
  store.complete_trial(id, record, verdict_of(TrialOutcome::kS, "held"), {});
  const auto detail = store.trial(id);
  ASSERT_TRUE(detail && detail->smart_cup);
  const pcb::SmartCupAttempt& read = detail->smart_cup->trial.attempts[0];
  EXPECT_TRUE(std::isnan(read.lifted_pa[2]));
  EXPECT_EQ(read.lifted_pa[1], record.smart_cup->attempts[0].lifted_pa[1]);
  EXPECT_TRUE(std::isnan(read.direction.x()));
  EXPECT_FALSE(std::isfinite(detail->smart_cup->trial.board_outline_m[1].x()));
  EXPECT_EQ(detail->smart_cup->trial.board_outline_m[1].y(), 0.5);
  EXPECT_EQ(detail->smart_cup->trial.attempts.size(), 2u);
}

TEST_F(PcbTrialStoreTest, TheWriterClassifiesEachKindWithItsOwnClassifierAndParams) {
  Recipe recipe = test::pcb_recipe();
  const TrialRecord record = test::pcb_record(0, 2500.0f);
  // The hold level the verdict uses is the recipe's: 2500 Pa carried holds
  // above 2000 and drops below 3000.
  EXPECT_EQ(db::classify_for_store(record, recipe).outcome, TrialOutcome::kS);
  recipe.smart_cup.hold_vacuum_pa = 3000.0;
  const Classification dropped = db::classify_for_store(record, recipe);
  EXPECT_EQ(dropped.outcome, TrialOutcome::kFM);
  EXPECT_EQ(dropped.reason, pcb::classify_smart_cup_trial(record, recipe.smart_cup).reason);
  // A meat record goes to the meat classifier with the recipe's thresholds.
  const Recipe meat = *builtin_recipe("belly-flat");
  const TrialRecord meat_trial = test::meat_record(0);
  const Classification meat_verdict = db::classify_for_store(meat_trial, meat);
  const Classification expected = classify_trial(meat_trial, meat.signals);
  EXPECT_EQ(meat_verdict.outcome, expected.outcome);
  EXPECT_EQ(meat_verdict.reason, expected.reason);
  // The same record called meat is no longer judged by its chambers.
  TrialRecord relabelled = record;
  relabelled.kind = CellKind::kMeat;
  EXPECT_EQ(db::classify_for_store(relabelled, recipe).reason,
            classify_trial(relabelled, recipe.signals).reason);

  {  // through the writer thread: the recipe of the cycle decides
    db::TrialWriter writer(file("w.db"));
    std::vector<db::WrittenTrial> told;  // written on the writer thread, read after flush()
    writer.on_written([&told](const db::WrittenTrial& w) { told.push_back(w); });
    writer.begin_cycle(recipe, 2).get();
    for (std::uint64_t i = 0; i < 2; ++i) {
      writer.on_phase(i, {Phase::kCapture, 0.0, 0.1, 1});
      writer.on_trial(test::pcb_record(i, i == 0 ? 2500.0f : 3500.0f));
    }
    writer.end_cycle("completed");
    writer.flush();
    EXPECT_EQ(writer.written(), 2u);
    ASSERT_EQ(told.size(), 2u);
    EXPECT_EQ(told[0].kind, CellKind::kPcb);
    EXPECT_EQ(told[0].jumps, 1);
    EXPECT_EQ(told[0].verdict.outcome, TrialOutcome::kFM);
    EXPECT_EQ(writer.write_errors(), 0u) << writer.last_error();
  }
  db::TrialStore store(file("w.db"));
  const db::TrialPage page = store.list_trials({}, std::nullopt, 10);
  ASSERT_EQ(page.trials.size(), 2u);
  EXPECT_EQ(page.trials[1].outcome, "FM");  // 2500 Pa carried, 3000 to hold
  EXPECT_EQ(page.trials[0].outcome, "S");   // 3500 Pa carried
  for (const auto& t : page.trials) {
    EXPECT_EQ(t.kind, "pcb");
    EXPECT_EQ(t.strategy, "haptic");
    EXPECT_EQ(t.jumps, 1);
  }
  EXPECT_EQ(store.trial(page.trials[0].id)->smart_cup->hold_vacuum_pa, 3000.0);
}

TEST_F(PcbTrialStoreTest, ListingsAndStatsFilterAndGroupByKind) {
  db::TrialStore store(file("kinds.db"));
  const Recipe meat = *builtin_recipe("belly-flat");
  const Recipe pcb = test::pcb_recipe();
  const auto meat_version = store.save_recipe(meat);
  const auto pcb_version = store.save_recipe(pcb);
  const auto meat_cycle = store.start_cycle(meat_version, 3);
  const auto pcb_cycle = store.start_cycle(pcb_version, 2);
  const TrialOutcome meat_outcomes[] = {TrialOutcome::kS, TrialOutcome::kS, TrialOutcome::kFL};
  for (std::uint64_t i = 0; i < 3; ++i) {
    const auto id = store.begin_trial(meat_cycle, meat_version, meat, i);
    store.complete_trial(id, test::meat_record(i), verdict_of(meat_outcomes[i], "set"), {});
  }
  {
    const auto id = store.begin_trial(pcb_cycle, pcb_version, pcb, 0);
    store.complete_trial(id, test::pcb_record(0), verdict_of(TrialOutcome::kS, "held"), {});
  }
  {  // three attempts, none held
    TrialRecord failed = test::pcb_record(1);
    failed.smart_cup->attempts[1].held = false;
    failed.smart_cup->attempts.push_back(failed.smart_cup->attempts[1]);
    failed.smart_cup->attempts[2].attempt = 3;
    failed.smart_cup->jumps = 2;
    const auto id = store.begin_trial(pcb_cycle, pcb_version, pcb, 1);
    store.complete_trial(id, failed, pcb::classify_smart_cup_trial(failed, pcb.smart_cup), {});
  }

  db::TrialFilter only_pcb;
  only_pcb.kind = "pcb";
  const auto pcb_page = store.list_trials(only_pcb, std::nullopt, 10);
  ASSERT_EQ(pcb_page.trials.size(), 2u);
  EXPECT_EQ(pcb_page.trials[0].outcome, "FL");
  EXPECT_EQ(pcb_page.trials[0].jumps, 2);
  EXPECT_EQ(pcb_page.trials[1].jumps, 1);
  db::TrialFilter only_meat;
  only_meat.kind = "meat";
  const auto meat_page = store.list_trials(only_meat, std::nullopt, 10);
  ASSERT_EQ(meat_page.trials.size(), 3u);
  for (const auto& t : meat_page.trials) {
    EXPECT_EQ(t.kind, "meat");
    EXPECT_FALSE(t.jumps.has_value());
  }
  EXPECT_EQ(store.list_trials({}, std::nullopt, 10).trials.size(), 5u);
  db::TrialFilter haptic;
  haptic.strategy = "haptic";
  EXPECT_EQ(store.list_trials(haptic, std::nullopt, 10).trials.size(), 2u);

  const auto pcb_rows = store.stats(db::StatsGroup::kRecipe, "", "", "pcb");
  ASSERT_EQ(pcb_rows.size(), 1u);
  EXPECT_EQ(pcb_rows[0].group, "pcb-l2-table-haptic");
  EXPECT_EQ(pcb_rows[0].kind, "pcb");
  EXPECT_EQ(pcb_rows[0].trials, 2);
  EXPECT_EQ(pcb_rows[0].s, 1);
  EXPECT_EQ(pcb_rows[0].fl, 1);
  // A pcb trial counts its smart-cup attempts: success within 2 of them.
  EXPECT_EQ(pcb_rows[0].attempts, (std::map<int, long>{{2, 1}, {3, 1}}));
  EXPECT_DOUBLE_EQ(pcb_rows[0].success_within(1).rate, 0.0);
  EXPECT_DOUBLE_EQ(pcb_rows[0].success_within(2).rate, 0.5);
  const auto meat_rows = store.stats(db::StatsGroup::kRecipe, "", "", "meat");
  ASSERT_EQ(meat_rows.size(), 1u);
  EXPECT_EQ(meat_rows[0].kind, "meat");
  EXPECT_EQ(meat_rows[0].trials, 3);

  const auto by_kind = store.stats(db::stats_group_from_string("kind"));
  ASSERT_EQ(by_kind.size(), 2u);
  EXPECT_EQ(by_kind[0].group, "meat");
  EXPECT_EQ(by_kind[0].trials, 3);
  EXPECT_EQ(by_kind[0].s, 2);
  EXPECT_EQ(by_kind[1].group, "pcb");
  EXPECT_EQ(by_kind[1].kind, "pcb");
  EXPECT_EQ(by_kind[1].trials, 2);
  // One day, two kinds: two rows, never a mixed rate.
  const auto by_day = store.stats(db::StatsGroup::kDay);
  ASSERT_EQ(by_day.size(), 2u);
  EXPECT_EQ(by_day[0].group, by_day[1].group);
  EXPECT_EQ(by_day[0].kind, "meat");
  EXPECT_EQ(by_day[1].kind, "pcb");
  EXPECT_TRUE(store.stats(db::StatsGroup::kRecipe, "", "", "fish").empty());
  EXPECT_THROW(db::stats_group_from_string("kinds"), InvalidInput);

  // The counts survive a rebuild, kind by kind.
  store.rebuild_outcome_counts();
  EXPECT_EQ(store.stats(db::StatsGroup::kKind)[1].trials, 2);
  // The schema refuses a kind it does not know.
  SQLite::Database raw(file("kinds.db").string(), SQLite::OPEN_READWRITE);
  EXPECT_THROW(raw.exec("UPDATE trials SET kind = 'fish' WHERE id = 1"), SQLite::Exception);
}

TEST_F(PcbTrialStoreTest, ACrashKeepsARunningPcbTrialWithItsChamberSamples) {
  const Recipe recipe = test::pcb_recipe();
  const TrialRecord record = test::pcb_record(0);
  const std::vector<pcb::ChamberSample>& all = record.smart_cup->chambers;
  const std::vector<pcb::ChamberSample> first(all.begin(), all.begin() + 300);
  const std::vector<pcb::ChamberSample> second(all.begin() + 300, all.begin() + 420);
  {  // the writer's process dies in the middle of the trial
    db::TrialWriter writer(file("crash.db"));
    writer.begin_cycle(recipe, 1).get();
    writer.on_phase(0, {Phase::kCapture, 0.0, 0.1, 1});
    writer.on_chambers(0, first);
    writer.on_chambers(0, second);
    writer.flush();
  }
  {  // a reader leaves it running
    db::TrialStore reader(file("crash.db"));
    const auto running = reader.trial(1);
    ASSERT_TRUE(running.has_value());
    EXPECT_EQ(running->summary.state, "running");
    EXPECT_EQ(running->summary.kind, "pcb");
    EXPECT_FALSE(running->summary.jumps.has_value());
  }
  db::TrialStore store(file("crash.db"), {}, db::Recovery::kAbortInterrupted);
  const auto detail = store.trial(1);
  ASSERT_TRUE(detail.has_value());
  EXPECT_EQ(detail->summary.state, "aborted");
  EXPECT_EQ(detail->summary.kind, "pcb");
  EXPECT_EQ(detail->summary.strategy, "haptic");
  ASSERT_TRUE(detail->smart_cup.has_value());
  EXPECT_EQ(detail->smart_cup->station, "table");
  EXPECT_EQ(detail->smart_cup->hold_vacuum_pa, 2000.0);
  const auto& kept = detail->smart_cup->trial.chambers;
  ASSERT_EQ(kept.size(), 420u);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(kept[k].t_s, all[k].t_s);
    EXPECT_EQ(kept[k].vacuum_pa, all[k].vacuum_pa);
  }
  SQLite::Database raw(file("crash.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM chamber_chunks").getInt(), 0);
  EXPECT_TRUE(store.stats(db::StatsGroup::kKind).empty());  // an aborted trial counts nowhere
}

TEST_F(PcbTrialStoreTest, APcbTrialEndedBeforeItsCaptureKeepsItsStreamedChambers) {
  db::TrialStore store(file("early.db"));
  const Recipe recipe = test::pcb_recipe();
  const auto version = store.save_recipe(recipe);
  const auto id = store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
  const TrialRecord full = test::pcb_record(0);
  const std::vector<pcb::ChamberSample> streamed(full.smart_cup->chambers.begin(),
                                                 full.smart_cup->chambers.begin() + 25);
  store.append_chamber_samples(id, streamed);
  TrialRecord record;
  record.kind = CellKind::kPcb;
  record.recipe_name = recipe.name;
  record.end = TrialEnd::kCameraFailed;
  const Classification verdict = db::classify_for_store(record, recipe);
  EXPECT_EQ(verdict.outcome, TrialOutcome::kAborted);
  store.complete_trial(id, record, verdict, {});
  const auto detail = store.trial(id);
  ASSERT_TRUE(detail && detail->smart_cup);
  EXPECT_EQ(detail->summary.state, "aborted");
  EXPECT_FALSE(detail->summary.jumps.has_value());
  EXPECT_TRUE(detail->smart_cup->trial.attempts.empty());
  ASSERT_EQ(detail->smart_cup->trial.chambers.size(), streamed.size());
  EXPECT_EQ(detail->smart_cup->trial.chambers.back().t_s, streamed.back().t_s);
  SQLite::Database raw(file("early.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM chamber_chunks").getInt(), 0);
}

TEST_F(PcbTrialStoreTest, AVersionNineFileMigratesAndEveryRowReadsBackAsMeat) {
  const Recipe recipe = *builtin_recipe("belly-flat");
  std::vector<db::TrialDetail> before;
  std::vector<db::StatsRow> stats_before;
  std::string csv_before;
  {  // a file as pickcell wrote it before cell kinds: four meat trials, one running
    db::TrialStore current(file("v9.db"));
    const auto version = current.save_recipe(recipe);
    const auto cycle = current.start_cycle(version, 4);
    const TrialOutcome outcomes[] = {TrialOutcome::kS, TrialOutcome::kFM, TrialOutcome::kFL};
    for (std::uint64_t i = 0; i < 3; ++i) {
      const auto id = current.begin_trial(cycle, version, recipe, i);
      TrialRecord r = test::meat_record(i);
      if (i == 1) {  // a regrasped one
        AttemptRecord released;
        released.attempt = 1;
        released.reason = "cup 2 leaked";
        released.failed_cups = {1};
        released.attach_vacuum_pa = {30000.0f, 1200.0f, 31000.0f};
        released.phases = {{Phase::kCapture, 0.0, 0.5, 1}};
        r.released_attempts.push_back(released);
        for (PhaseMarker& m : r.phases) m.attempt = 2;
      }
      current.complete_trial(id, r, verdict_of(outcomes[i], "set"), {});
    }
    current.begin_trial(cycle, version, recipe, 3);
    current.append_samples(4, test::meat_record(3).vacuum);
    for (std::int64_t id = 1; id <= 4; ++id) before.push_back(*current.trial(id));
    stats_before = current.stats(db::StatsGroup::kRecipe);
    csv_before = current.export_csv();
    SQLite::Database raw(file("v9.db").string(), SQLite::OPEN_READWRITE);
    test::drop_v10(raw);
    raw.exec("PRAGMA user_version = 9");
    ASSERT_EQ(raw.execAndGet("SELECT count(*) FROM pragma_table_info('trials') WHERE name = "
                             "'kind'")
                  .getInt(),
              0);
  }
  db::TrialStore upgraded(file("v9.db"));
  EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
  for (std::int64_t id = 1; id <= 4; ++id) {
    const auto after = upgraded.trial(id);
    ASSERT_TRUE(after.has_value()) << id;
    const db::TrialDetail& was = before[static_cast<std::size_t>(id - 1)];
    EXPECT_EQ(after->summary.kind, "meat");
    EXPECT_FALSE(after->summary.jumps.has_value());
    EXPECT_FALSE(after->smart_cup.has_value());
    EXPECT_EQ(after->summary.state, was.summary.state);
    EXPECT_EQ(after->summary.outcome, was.summary.outcome);
    EXPECT_EQ(after->summary.reason, was.summary.reason);
    EXPECT_EQ(after->summary.strategy, was.summary.strategy);
    EXPECT_EQ(after->summary.started_utc, was.summary.started_utc);
    EXPECT_EQ(after->summary.ended_utc, was.summary.ended_utc);
    EXPECT_EQ(after->summary.duration_s, was.summary.duration_s);
    EXPECT_EQ(after->summary.attempts, was.summary.attempts);
    EXPECT_EQ(after->plan_json, was.plan_json);
    EXPECT_EQ(after->analytics_json, was.analytics_json);
    ASSERT_EQ(after->events.size(), was.events.size());
    for (std::size_t k = 0; k < was.events.size(); ++k) {
      EXPECT_EQ(after->events[k].phase, was.events[k].phase);
      EXPECT_EQ(after->events[k].start_s, was.events[k].start_s);
      EXPECT_EQ(after->events[k].attempt, was.events[k].attempt);
    }
    ASSERT_EQ(after->traces.size(), was.traces.size());
    for (std::size_t k = 0; k < was.traces.size(); ++k)
      EXPECT_EQ(after->traces[k].vacuum_pa, was.traces[k].vacuum_pa);
    ASSERT_EQ(after->payload.has_value(), was.payload.has_value());
    if (was.payload) {
      EXPECT_EQ(after->payload->mass_kg, was.payload->mass_kg);
    }
    ASSERT_EQ(after->released_attempts.size(), was.released_attempts.size());
    for (std::size_t k = 0; k < was.released_attempts.size(); ++k) {
      EXPECT_EQ(after->released_attempts[k].reason, was.released_attempts[k].reason);
      EXPECT_EQ(after->released_attempts[k].failed_cups, was.released_attempts[k].failed_cups);
    }
  }
  const auto stats_after = upgraded.stats(db::StatsGroup::kRecipe);
  ASSERT_EQ(stats_after.size(), stats_before.size());
  EXPECT_EQ(stats_after[0].kind, "meat");
  EXPECT_EQ(stats_after[0].trials, stats_before[0].trials);
  EXPECT_EQ(stats_after[0].s, stats_before[0].s);
  EXPECT_EQ(stats_after[0].fm, stats_before[0].fm);
  EXPECT_EQ(stats_after[0].attempts, stats_before[0].attempts);
  EXPECT_EQ(upgraded.stats(db::StatsGroup::kKind, "", "", "meat")[0].trials, 3);
  EXPECT_TRUE(upgraded.stats(db::StatsGroup::kKind, "", "", "pcb").empty());
  EXPECT_EQ(upgraded.export_csv(), csv_before);
  // The migrated file takes pcb trials beside the old ones.
  const Recipe pcb = test::pcb_recipe();
  const auto version = upgraded.save_recipe(pcb);
  const auto id = upgraded.begin_trial(upgraded.start_cycle(version, 1), version, pcb, 0);
  upgraded.complete_trial(id, test::pcb_record(0), verdict_of(TrialOutcome::kS, "held"), {});
  EXPECT_EQ(upgraded.stats(db::StatsGroup::kKind).size(), 2u);
  // The running trial left by the old pickcell is recovered as before.
  {
    db::TrialStore recovering(file("v9.db"), {}, db::Recovery::kAbortInterrupted);
    const auto interrupted = recovering.trial(4);
    EXPECT_EQ(interrupted->summary.state, "aborted");
    EXPECT_EQ(interrupted->summary.kind, "meat");
    EXPECT_EQ(interrupted->traces.size(), 3u);
  }
}

TEST_F(PcbTrialStoreTest, TheIntegrityChecksCoverTheSmartCupTables) {
  const fs::path path = file("checked.db");
  {
    db::TrialStore store(path);
    const Recipe recipe = test::pcb_recipe();
    const auto version = store.save_recipe(recipe);
    const auto cycle = store.start_cycle(version, 3);
    for (std::uint64_t i = 0; i < 3; ++i) {
      const auto id = store.begin_trial(cycle, version, recipe, i);
      store.complete_trial(id, test::pcb_record(i), verdict_of(TrialOutcome::kS, "held"), {});
    }
  }
  EXPECT_TRUE(db::check_integrity(path, db::IntegrityDepth::kFull).ok());
  // The read-only check leaves a WAL behind: fold it in, so that every page
  // is in the main file, where the damage goes.
  {
    SQLite::Database writer(path.string(), SQLite::OPEN_READWRITE);
    writer.exec("PRAGMA journal_mode = DELETE");
  }
  // Damage the attempts table's root page (a WITHOUT ROWID table is an index
  // b-tree): its first cell pointer past the end of the page.
  ASSERT_FALSE(fs::exists(path.string() + "-wal"));
  std::int64_t page = 0, page_size = 0;
  {
    SQLite::Database raw(path.string(), SQLite::OPEN_READONLY);
    page = raw.execAndGet("SELECT rootpage FROM sqlite_master WHERE name = 'smart_cup_attempts'")
               .getInt64();
    page_size = raw.execAndGet("PRAGMA page_size").getInt64();
  }
  ASSERT_GT(page, 1);
  {
    std::fstream bytes(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::streamoff start = (page - 1) * page_size;
    bytes.seekg(start);
    const int type = bytes.get();
    ASSERT_TRUE(type == 0x0a || type == 0x02) << "not an index b-tree page: " << type;
    bytes.seekp(start + (type == 0x0a ? 8 : 12));
    bytes.write("\xff\xff", 2);
    ASSERT_TRUE(bytes.flush());
  }
  const std::string before = test::file_bytes(path);
  EXPECT_FALSE(db::check_integrity(path, db::IntegrityDepth::kQuick).ok());
  EXPECT_FALSE(db::check_integrity(path, db::IntegrityDepth::kFull).ok());
  EXPECT_THROW(db::TrialStore store(path), db::CorruptDatabase);
  EXPECT_EQ(test::file_bytes(path), before);
}

}  // namespace
}  // namespace pickcell
