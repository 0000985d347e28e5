// The store's plant side: the MQTT outbox written with each trial, its bound,
// and the state history OEE reads.

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/meat/trace_analytics.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "sim_runs.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

class PlantStoreTest : public test::TempDirTest {
 protected:
  /// Runs `n` sim trials into `store`; how many it wrote before a write failed.
  static int write_trials(db::TrialStore& store, int n, const Recipe& recipe) {
    const auto version = store.save_recipe(recipe);
    const auto cycle_id = store.start_cycle(version, n);
    sim::SimRig rig(recipe, 1);
    for (int i = 0; i < n; ++i) {
      const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
      try {
        const auto id = store.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
        store.complete_trial(id, record, classify_trial(record, recipe.signals),
                             analyse_traces(record, recipe.signals));
      } catch (const IoError&) {
        return i;
      }
    }
    return n;
  }
  /// One seeded sim trial with the verdict and analytics the writer stores with it.
  struct ClassifiedTrial {
    TrialRecord record;
    Classification verdict;
    TrialAnalytics analytics;
  };
  static ClassifiedTrial classified_trial(const Recipe& recipe, std::uint64_t seed) {
    sim::SimRig rig(recipe, seed);
    ClassifiedTrial t;
    t.record = rig.cycle.run_trial(recipe, 0);
    t.verdict = classify_trial(t.record, recipe.signals);
    t.analytics = analyse_traces(t.record, recipe.signals);
    return t;
  }
  static long rows(const std::filesystem::path& db, const std::string& sql) {
    SQLite::Database raw(db.string());
    return raw.execAndGet(sql).getInt();
  }
};

TEST_F(PlantStoreTest, EveryStoredTrialGetsAnOutboxRowInOrder) {
  db::TrialStore store(file("a.db"), db::StoreLimits{0, 100});
  ASSERT_EQ(write_trials(store, 4, test::recipe("belly-flat")), 4);
  const auto pending = store.outbox_pending(10);
  ASSERT_EQ(pending.size(), 4u);
  for (std::size_t i = 1; i < pending.size(); ++i) {
    EXPECT_GT(pending[i].id, pending[i - 1].id);
    EXPECT_GT(pending[i].trial_id, pending[i - 1].trial_id);
  }
  store.mark_outbox_sent({pending[0].id});
  EXPECT_EQ(store.outbox_pending_count(), 3);
  EXPECT_EQ(store.outbox_pending(10).front().trial_id, pending[1].trial_id);
}

// The publisher's connection sees the writer's commits in its data version,
// and not its own marks (so marking does not make it read the outbox again).
TEST_F(PlantStoreTest, TheDataVersionChangesWithTheWritersCommitsOnly) {
  db::TrialStore writer(file("v.db"), db::StoreLimits{0, 100});
  db::TrialStore publisher(file("v.db"), db::StoreLimits{0, 100});
  const std::int64_t before = publisher.data_version();
  EXPECT_EQ(publisher.data_version(), before);
  ASSERT_EQ(write_trials(writer, 2, test::recipe("belly-flat")), 2);
  const std::int64_t written = publisher.data_version();
  EXPECT_NE(written, before);
  const auto pending = publisher.outbox_pending(10);
  ASSERT_EQ(pending.size(), 2u);
  publisher.mark_outbox_sent({pending[0].id});
  EXPECT_EQ(publisher.data_version(), written);
  ASSERT_EQ(write_trials(writer, 1, test::recipe("belly-flat")), 1);
  EXPECT_NE(publisher.data_version(), written);
}

// A trial written in one go (its start and end found waiting together) is
// stored as begin_trial + complete_trial store it, its outbox row with it,
// and keeps the start it was given.
TEST_F(PlantStoreTest, ATrialStoredInOneTransactionEqualsOneBegunAndCompleted) {
  const Recipe recipe = test::recipe("belly-flat");
  const auto [record, verdict, analytics] = classified_trial(recipe, 3);
  db::TrialStore two(file("two.db"), db::StoreLimits{0, 100});
  db::TrialStore one(file("one.db"), db::StoreLimits{0, 100});
  const auto v2 = two.save_recipe(recipe);
  const auto v1 = one.save_recipe(recipe);
  const auto id2 = two.begin_trial(two.start_cycle(v2, 1), v2, recipe, 0);
  two.complete_trial(id2, record, verdict, analytics);
  const std::string started = "2026-12-17T07:00:00.125Z";
  const auto id1 =
      one.store_trial(one.start_cycle(v1, 1), v1, recipe, 0, started, record, verdict, analytics);
  const auto a = one.trial(id1);
  const auto b = two.trial(id2);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->summary.started_utc, started);
  EXPECT_EQ(a->summary.state, b->summary.state);
  EXPECT_EQ(a->summary.outcome, b->summary.outcome);
  EXPECT_EQ(a->summary.reason, b->summary.reason);
  EXPECT_EQ(a->summary.attempts, b->summary.attempts);
  EXPECT_EQ(a->plan_json, b->plan_json);
  EXPECT_EQ(a->analytics_json, b->analytics_json);
  EXPECT_EQ(a->events.size(), b->events.size());
  ASSERT_EQ(a->traces.size(), b->traces.size());
  for (std::size_t k = 0; k < a->traces.size(); ++k)
    EXPECT_EQ(a->traces[k].vacuum_pa, b->traces[k].vacuum_pa);
  const auto pending = one.outbox_pending(10);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].trial_id, id1);
  EXPECT_EQ(rows(file("one.db"), "SELECT count(*) FROM trials WHERE state = 'running'"), 0);
  EXPECT_EQ(one.stats(db::StatsGroup::kRecipe).at(0).trials, 1);
}

TEST_F(PlantStoreTest, WithoutABrokerThereIsNoOutbox) {
  db::TrialStore store(file("a.db"));
  ASSERT_EQ(write_trials(store, 2, test::recipe("belly-flat")), 2);
  EXPECT_EQ(store.outbox_pending_count(), 0);
}

TEST_F(PlantStoreTest, AFullOutboxStoresTheTrialAndCountsIt) {
  db::TrialStore store(file("a.db"), db::StoreLimits{0, 3});
  ASSERT_EQ(write_trials(store, 5, test::recipe("belly-flat")), 5);
  EXPECT_EQ(store.count_trials("completed"), 5);
  EXPECT_EQ(store.outbox_pending_count(), 3);
  EXPECT_EQ(store.outbox_refused(), 2);
}

// The bound is kept without counting the outbox for every trial; a full
// outbox takes rows again as soon as the publisher marks some sent.
TEST_F(PlantStoreTest, AFullOutboxTakesRowsAgainOnceThePublisherMarksSome) {
  const Recipe recipe = test::recipe("belly-flat");
  db::TrialStore store(file("a.db"), db::StoreLimits{0, 3});
  db::TrialStore publisher(file("a.db"));
  ASSERT_EQ(write_trials(store, 4, recipe), 4);
  EXPECT_EQ(store.outbox_refused(), 1);
  const auto pending = publisher.outbox_pending(2);
  ASSERT_EQ(pending.size(), 2u);
  publisher.mark_outbox_sent({pending[0].id, pending[1].id});
  ASSERT_EQ(write_trials(store, 3, recipe), 3);
  EXPECT_EQ(store.outbox_pending_count(), 3);
  EXPECT_EQ(store.outbox_refused(), 2);  // the room for two, then full again
}

// The outbox row is in the trial's transaction: when the disk fills, the
// write that fails leaves neither, so every completed trial has its row.
TEST_F(PlantStoreTest, AFailedTrialWriteLeavesNoOutboxRowAndNoTrial) {
  db::TrialStore store(file("full.db"), db::StoreLimits{256 * 1024, 1000});
  const int written = write_trials(store, 100, test::recipe("belly-flat"));
  ASSERT_LT(written, 100) << "the disk limit did not stop the writes";
  ASSERT_GT(written, 0);
  EXPECT_EQ(rows(file("full.db"), "SELECT count(*) FROM trials WHERE state = 'completed'"),
            written);
  EXPECT_EQ(rows(file("full.db"),
                 "SELECT count(*) FROM mqtt_outbox o JOIN trials t ON t.id = o.trial_id "
                 "WHERE t.state = 'completed'"),
            written);
  EXPECT_EQ(rows(file("full.db"), "SELECT count(*) FROM mqtt_outbox"), written);
}

TEST_F(PlantStoreTest, TheWriterRecordsStatesInOrderAndCountsARefusedRow) {
  {
    db::TrialWriter writer(file("w.db"), 64, db::StoreLimits{0, 1});
    writer.record_state(PackmlState::kIdle, "2026-12-14T06:00:00.000Z");
    writer.record_state(PackmlState::kStarting, "2026-12-14T06:10:00.000Z");
    writer.record_state(PackmlState::kExecute, "2026-12-14T06:10:01.000Z");
    writer.record_state(PackmlState::kComplete, "2026-12-14T07:00:00.000Z");
    writer.flush();
  }
  db::TrialStore store(file("w.db"));
  const auto from = *plant::parse_utc("2026-12-14T06:30Z");
  const auto to = *plant::parse_utc("2026-12-14T08:00Z");
  const auto changes = store.state_changes(from, to);
  // The state the range begins in, then the change within it.
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].state, PackmlState::kExecute);
  EXPECT_EQ(changes[0].at, *plant::parse_utc("2026-12-14T06:10:01Z"));
  EXPECT_EQ(changes[1].state, PackmlState::kComplete);
}

TEST_F(PlantStoreTest, TrialPointsCarryTheirRecipeVersionsRatedRate) {
  db::TrialStore store(file("a.db"));
  Recipe fast = test::recipe("belly-flat");
  fast.rated_picks_per_min = 12.0;
  ASSERT_EQ(write_trials(store, 3, fast), 3);
  const auto now = plant::parse_utc(utc_now());
  ASSERT_TRUE(now);
  const auto points = store.trial_points(*now - 3'600'000, *now + 1000);
  ASSERT_EQ(points.size(), 3u);
  for (const auto& p : points) EXPECT_DOUBLE_EQ(p.rated_picks_per_min, 12.0);
  // A version saved before the field (its JSON lacks it) is rated at the default.
  {
    SQLite::Database raw(file("a.db").string(), SQLite::OPEN_READWRITE);
    raw.exec("UPDATE recipe_versions SET json = json_remove(json, '$.rated_picks_per_min')");
  }
  for (const auto& p : store.trial_points(*now - 3'600'000, *now + 1000))
    EXPECT_DOUBLE_EQ(p.rated_picks_per_min, Recipe{}.rated_picks_per_min);
}

// Group commit (the writer's, when it finds several writes queued): a batch's
// trials, outbox rows and refused count appear together at its commit, or not
// at all when it is rolled back.
TEST_F(PlantStoreTest, ABatchStoresItsTrialsTogetherOrNone) {
  const Recipe recipe = test::recipe("belly-flat");
  const ClassifiedTrial t = classified_trial(recipe, 5);
  db::TrialStore store(file("batch.db"), db::StoreLimits{0, 2});
  db::TrialStore reader(file("batch.db"));
  const auto version = store.save_recipe(recipe);
  const auto cycle = store.start_cycle(version, 6);
  const auto write_three = [&] {
    for (std::uint64_t k = 0; k < 3; ++k)
      store.store_trial(cycle, version, recipe, k, utc_now(), t.record, t.verdict, t.analytics);
  };
  store.begin_batch();
  write_three();
  EXPECT_EQ(store.count_trials(), 3);  // its own writes, uncommitted
  EXPECT_EQ(reader.count_trials(), 0);
  EXPECT_EQ(store.outbox_refused(), 1);
  store.rollback_batch();
  EXPECT_EQ(store.count_trials(), 0);
  EXPECT_EQ(store.outbox_pending_count(), 0);
  EXPECT_EQ(store.outbox_refused(), 0);
  store.begin_batch();
  write_three();
  store.commit_batch();
  EXPECT_EQ(reader.count_trials("completed"), 3);
  EXPECT_EQ(reader.outbox_pending_count(), 2);
  EXPECT_EQ(store.outbox_refused(), 1);
  EXPECT_EQ(reader.stats(db::StatsGroup::kRecipe).at(0).trials, 3);
  // Each write outside a batch commits on its own again.
  store.store_trial(cycle, version, recipe, 3, utc_now(), t.record, t.verdict, t.analytics);
  EXPECT_EQ(reader.count_trials(), 4);
}

// Trials queued while the writer waits (here on another connection's lock) go
// into one batch; one of them that the database refuses (a trigger) is the
// only one lost, counted once, and the rest are stored with their outbox rows.
TEST_F(PlantStoreTest, AWriteThatFailsInTheWritersBatchLosesOnlyItself) {
  const Recipe recipe = test::recipe("belly-flat");
  sim::SimRig rig(recipe, 7);
  db::TrialWriter writer(file("w.db"), 64, db::StoreLimits{0, 100});
  writer.begin_cycle(recipe, 6).get();
  writer.flush();
  SQLite::Database other(file("w.db").string(), SQLite::OPEN_READWRITE);
  other.exec(
      "CREATE TRIGGER refuse_the_fourth BEFORE INSERT ON trials WHEN NEW.trial_index = 3 "
      "BEGIN SELECT RAISE(ABORT, 'refused by the test'); END");
  other.exec("BEGIN IMMEDIATE");
  for (std::uint64_t k = 0; k < 6; ++k) {
    writer.on_phase(k, PhaseMarker{Phase::kCapture, 0.0, 0.0, 1});
    writer.on_trial(rig.cycle.run_trial(recipe, k));
  }
  other.exec("COMMIT");
  writer.flush();
  EXPECT_EQ(writer.written(), 5u);
  EXPECT_EQ(writer.write_errors(), 1u);
  EXPECT_NE(writer.last_error().find("refused by the test"), std::string::npos)
      << writer.last_error();
  EXPECT_EQ(rows(file("w.db"), "SELECT count(*) FROM trials WHERE state = 'completed'"), 5);
  EXPECT_EQ(rows(file("w.db"), "SELECT count(*) FROM trials WHERE trial_index = 3"), 0);
  EXPECT_EQ(rows(file("w.db"), "SELECT count(*) FROM mqtt_outbox"), 5);
  EXPECT_EQ(rows(file("w.db"), "SELECT sum(n) FROM outcome_counts"), 5);
}

// The publisher reads a window of rows and their trials in one read
// transaction: one snapshot, which a commit meanwhile does not change.
TEST_F(PlantStoreTest, AReadTransactionReadsOneSnapshot) {
  const Recipe recipe = test::recipe("belly-flat");
  db::TrialStore writer(file("snap.db"), db::StoreLimits{0, 100});
  db::TrialStore reader(file("snap.db"), db::StoreLimits{0, 100});
  ASSERT_EQ(write_trials(writer, 2, recipe), 2);
  {
    db::TrialStore::ReadTransaction reading(reader);
    ASSERT_EQ(reader.outbox_pending(10).size(), 2u);
    ASSERT_EQ(write_trials(writer, 1, recipe), 1);  // not blocked by the reader
    EXPECT_EQ(reader.outbox_pending(10).size(), 2u);
    EXPECT_EQ(reader.count_trials(), 2);
  }
  EXPECT_EQ(reader.outbox_pending(10).size(), 3u);
  EXPECT_EQ(reader.count_trials(), 3);
}

}  // namespace
}  // namespace pickcell
