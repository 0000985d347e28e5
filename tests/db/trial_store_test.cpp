#include "pickcell/db/trial_store.hpp"

#include <SQLiteCpp/Database.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/fs.h>
#include <pwd.h>
#include <sqlite3.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "pickcell/core/cycle/cycle_runner.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/db/trace_blob.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "pickcell/db/wilson.hpp"
#include "schema_downgrade.hpp"
#include "sim_runs.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;

class TrialStoreTest : public test::TempDirTest {
 protected:
  fs::path path(const std::string& name) const { return file(name); }
};

TEST(Wilson, KnownIntervals) {
  const db::RateInterval zero = db::wilson_interval(0, 54);
  EXPECT_DOUBLE_EQ(zero.rate, 0.0);
  EXPECT_NEAR(zero.high, 0.0664, 0.0005);
  const db::RateInterval r = db::wilson_interval(8, 54);  // 14.8%
  EXPECT_NEAR(r.low, 0.0771, 0.0005);
  EXPECT_NEAR(r.high, 0.2657, 0.0005);
  EXPECT_EQ(db::wilson_interval(0, 0).high, 1.0);
}

TEST(TraceBlob, RoundTripAndBadLength) {
  const std::vector<float> v = {0.0f, 1.5f, -2.25f, 61234.5f};
  EXPECT_EQ(db::decode_f32le(db::encode_f32le(v)), v);
  EXPECT_EQ(db::encode_f32le(v).size(), 16u);
  EXPECT_THROW(db::decode_f32le("abc"), InvalidInput);
}

TEST_F(TrialStoreTest, NewFileIsMigratedToTheCurrentSchema) {
  db::TrialStore store(path("a.db"));
  EXPECT_EQ(store.schema_version(), db::kSchemaVersion);
  SQLite::Database raw(path("a.db").string());
  EXPECT_EQ(raw.execAndGet("PRAGMA journal_mode").getString(), "wal");
  EXPECT_TRUE(raw.tableExists("traces"));
}

// Takes a current file back to the tables of version 3 (before users and
// deletable recipes). The access tables are the access store's now; a file
// the trial store alone made has none.
// Version 8: before regrasp attempts (the outcome counts without attempts).
void drop_v9(SQLite::Database& raw) {
  test::drop_v10(raw);
  raw.exec(R"sql(
    DROP TABLE attempt_traces; DROP TABLE attempts;
    ALTER TABLE events DROP COLUMN attempt; ALTER TABLE trials DROP COLUMN attempts;
    CREATE TABLE counts_v8 (day TEXT NOT NULL, recipe_name TEXT NOT NULL,
      strategy TEXT NOT NULL, product TEXT NOT NULL, outcome TEXT NOT NULL, n INTEGER NOT NULL,
      PRIMARY KEY (day, recipe_name, strategy, product, outcome)) WITHOUT ROWID;
    INSERT INTO counts_v8 SELECT day, recipe_name, strategy, product, outcome, sum(n)
      FROM outcome_counts GROUP BY 1, 2, 3, 4, 5;
    DROP TABLE outcome_counts; ALTER TABLE counts_v8 RENAME TO outcome_counts;
  )sql");
}
void drop_v8(SQLite::Database& raw) {
  drop_v9(raw);
  raw.exec("ALTER TABLE cycles DROP COLUMN end_detail;");
}
void drop_v7(SQLite::Database& raw) {
  drop_v8(raw);
  raw.exec("DROP TABLE payload_traces; ALTER TABLE trials DROP COLUMN plan_time_s;");
}

void downgrade_to_v3(SQLite::Database& raw) {
  drop_v7(raw);
  raw.exec("DROP TABLE IF EXISTS sessions;");
  raw.exec("DROP TABLE IF EXISTS users; DROP TABLE IF EXISTS api_tokens;");
  raw.exec("DROP TABLE IF EXISTS audit;");
  raw.exec("DROP INDEX trials_by_cycle; ALTER TABLE recipes DROP COLUMN deleted_utc;");
  raw.exec("ALTER TABLE trials DROP COLUMN cloud_preview;");
  raw.exec("PRAGMA user_version = 3");
}

// SQLite's memory statistics are off in every process that links the store
// (their one mutex serialised sim-plant's 50 cells), so SQLite counts nothing
// however much a store allocates.
TEST_F(TrialStoreTest, SqliteKeepsNoMemoryStatistics) {
  db::TrialStore store(path("memstatus.db"));
  const Recipe recipe = test::recipe("belly-flat");
  const auto version = store.save_recipe(recipe);
  const auto id = store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
  sim::SimRig rig(recipe, 1);
  const TrialRecord record = rig.cycle.run_trial(recipe, 0);
  store.complete_trial(id, record, classify_trial(record, recipe.signals), {});
  ASSERT_TRUE(store.trial(id).has_value());
  EXPECT_EQ(sqlite3_memory_used(), 0);
  EXPECT_EQ(sqlite3_memory_highwater(0), 0);
}

TEST_F(TrialStoreTest, OlderSchemaVersionsAreUpgradedAndNewerRefused) {
  {  // version 0: an empty SQLite file from before the first migration
    SQLite::Database raw(path("v0.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    raw.exec("PRAGMA user_version = 0");
  }
  EXPECT_EQ(db::TrialStore(path("v0.db")).schema_version(), db::kSchemaVersion);
  {  // version 1, with a completed trial: upgrading to 2 counts it
    db::TrialStore current(path("v1.db"));
    const Recipe recipe = test::recipe("belly-flat");
    const auto version = current.save_recipe(recipe);
    const auto id = current.begin_trial(current.start_cycle(version, 1), version, recipe, 0);
    SQLite::Database raw(path("v1.db").string(), SQLite::OPEN_READWRITE);
    downgrade_to_v3(raw);
    raw.exec("UPDATE trials SET state = 'completed', outcome = 'FL' WHERE id = " +
             std::to_string(id));
    raw.exec("DROP TABLE outcome_counts");
    raw.exec("DROP TABLE trace_chunks");
    raw.exec("PRAGMA user_version = 1");
  }
  {
    db::TrialStore upgraded(path("v1.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    const auto rows = upgraded.stats(db::StatsGroup::kStrategy);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].fl, 1);
  }
  {  // version 2: before trace chunks
    db::TrialStore current(path("v2.db"));
    SQLite::Database raw(path("v2.db").string(), SQLite::OPEN_READWRITE);
    downgrade_to_v3(raw);
    raw.exec("DROP TABLE trace_chunks");
    raw.exec("PRAGMA user_version = 2");
  }
  {
    db::TrialStore upgraded(path("v2.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    SQLite::Database raw(path("v2.db").string());
    EXPECT_TRUE(raw.tableExists("trace_chunks"));
  }
  {  // version 3: before users, tokens, audit and deletable recipes
    db::TrialStore current(path("v3.db"));
    current.save_recipe(test::recipe("belly-flat"));
    SQLite::Database raw(path("v3.db").string(), SQLite::OPEN_READWRITE);
    downgrade_to_v3(raw);
  }
  {
    db::TrialStore upgraded(path("v3.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    EXPECT_EQ(upgraded.recipes().size(), 1u);
  }
  {  // the access store adds its own tables to the upgraded file
    db::AccessStore access(path("v3.db"), db::PasswordCost::minimum());
    SQLite::Database raw(path("v3.db").string());
    for (const char* table : {"users", "api_tokens", "audit", "sessions"})
      EXPECT_TRUE(raw.tableExists(table)) << table;
  }
  {  // version 4: before cloud previews
    db::TrialStore current(path("v4.db"));
    current.save_recipe(test::recipe("belly-flat"));
    SQLite::Database raw(path("v4.db").string(), SQLite::OPEN_READWRITE);
    drop_v7(raw);
    raw.exec("ALTER TABLE trials DROP COLUMN cloud_preview;");
    raw.exec("PRAGMA user_version = 4");
  }
  {
    db::TrialStore upgraded(path("v4.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    SQLite::Database raw(path("v4.db").string());
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM pragma_table_info('trials') "
                             "WHERE name = 'cloud_preview'")
                  .getInt(),
              1);
  }
  {  // version 5
    db::TrialStore current(path("v5.db"));
    current.save_recipe(test::recipe("belly-flat"));
    SQLite::Database raw(path("v5.db").string(), SQLite::OPEN_READWRITE);
    drop_v7(raw);
    raw.exec("PRAGMA user_version = 5");
  }
  {
    db::TrialStore upgraded(path("v5.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    EXPECT_EQ(upgraded.recipes().size(), 1u);
  }
  std::int64_t v6_trial = 0;
  {  // version 6: before payload traces and plan times, with a completed trial
    db::TrialStore current(path("v6.db"));
    const Recipe recipe = test::recipe("belly-flat");
    const auto version = current.save_recipe(recipe);
    v6_trial = current.begin_trial(current.start_cycle(version, 1), version, recipe, 0);
    SQLite::Database raw(path("v6.db").string(), SQLite::OPEN_READWRITE);
    drop_v7(raw);
    raw.exec("UPDATE trials SET state = 'completed', outcome = 'S'");
    raw.exec("PRAGMA user_version = 6");
  }
  {
    db::TrialStore upgraded(path("v6.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    const auto old_trial = upgraded.trial_signals(v6_trial);
    ASSERT_TRUE(old_trial.has_value());
    EXPECT_FALSE(old_trial->has_payload);
    EXPECT_FALSE(upgraded.trial(v6_trial)->plan_time_s.has_value());
    SQLite::Database raw(path("v6.db").string());
    EXPECT_TRUE(raw.tableExists("payload_traces"));
    EXPECT_TRUE(raw.execAndGet("SELECT plan_time_s FROM trials").isNull());
  }
  {  // version 7: before cycles.end_detail
    { db::TrialStore current(path("v7.db")); }
    SQLite::Database raw(path("v7.db").string(), SQLite::OPEN_READWRITE);
    drop_v8(raw);
    raw.exec("PRAGMA user_version = 7");
  }
  {
    db::TrialStore upgraded(path("v7.db"));
    EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
    SQLite::Database raw(path("v7.db").string());
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM pragma_table_info('cycles') "
                             "WHERE name = 'end_detail'")
                  .getInt(),
              1);
  }
  {  // version 8: before regrasp attempts (see VersionEightTrialsMigrateWithOneAttempt)
    { db::TrialStore current(path("v8.db")); }
    SQLite::Database raw(path("v8.db").string(), SQLite::OPEN_READWRITE);
    drop_v9(raw);
    raw.exec("PRAGMA user_version = 8");
  }
  EXPECT_EQ(db::TrialStore(path("v8.db")).schema_version(), db::kSchemaVersion);
  {
    SQLite::Database raw(path("newer.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    raw.exec("PRAGMA user_version = " + std::to_string(db::kSchemaVersion + 1));
  }
  EXPECT_THROW(db::TrialStore store(path("newer.db")), InvalidInput);
}

TEST_F(TrialStoreTest, VersionEightTrialsMigrateWithOneAttempt) {
  const Recipe recipe = test::recipe("belly-flat");
  std::vector<std::string> outcomes;
  {  // a v8 file with three classified trials and their counts
    db::TrialStore current(path("old8.db"));
    const auto version = current.save_recipe(recipe);
    const auto cycle_id = current.start_cycle(version, 3);
    sim::SimRig rig(recipe, 5);
    for (int i = 0; i < 3; ++i) {
      const auto id = current.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
      const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
      const Classification verdict = classify_trial(record, recipe.signals);
      outcomes.emplace_back(to_string(verdict.outcome));
      current.complete_trial(id, record, verdict, analyse_traces(record, recipe.signals));
    }
    SQLite::Database raw(path("old8.db").string(), SQLite::OPEN_READWRITE);
    drop_v9(raw);
    raw.exec("PRAGMA user_version = 8");
    ASSERT_EQ(raw.execAndGet("SELECT sum(n) FROM outcome_counts").getInt(), 3);
  }
  db::TrialStore upgraded(path("old8.db"));
  EXPECT_EQ(upgraded.schema_version(), db::kSchemaVersion);
  const auto rows = upgraded.stats(db::StatsGroup::kRecipe);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].trials, 3);
  EXPECT_EQ(rows[0].attempts, (std::map<int, long>{{1, 3}}));
  const long s = std::count(outcomes.begin(), outcomes.end(), "S");
  EXPECT_EQ(rows[0].s, s);
  EXPECT_DOUBLE_EQ(rows[0].success_within(1).rate, s / 3.0);
  EXPECT_DOUBLE_EQ(rows[0].mean_attempts(), 1.0);
  for (std::int64_t id = 1; id <= 3; ++id) {
    const auto detail = upgraded.trial(id);
    ASSERT_TRUE(detail.has_value());
    EXPECT_EQ(detail->summary.attempts, 1);
    EXPECT_TRUE(detail->released_attempts.empty());
    EXPECT_EQ(detail->summary.outcome, outcomes[static_cast<std::size_t>(id - 1)]);
    ASSERT_EQ(detail->events.size(), 9u);  // the old events are attempt 1's
    for (const PhaseMarker& m : detail->events) EXPECT_EQ(m.attempt, 1);
    EXPECT_EQ(detail->traces.size(), 3u);
  }
  // A trial written after the upgrade counts beside the old ones.
  const auto version = upgraded.save_recipe(recipe);
  const auto id = upgraded.begin_trial(upgraded.start_cycle(version, 1), version, recipe, 9);
  sim::SimRig rig(recipe, 6);
  const TrialRecord record = rig.cycle.run_trial(recipe, 0);
  upgraded.complete_trial(id, record, classify_trial(record, recipe.signals),
                          analyse_traces(record, recipe.signals));
  EXPECT_EQ(upgraded.stats(db::StatsGroup::kRecipe)[0].attempts.at(1), 4);
}

TEST_F(TrialStoreTest, EveryAttemptIsStoredAndTheOutcomeIsTheFinalOnes) {
  db::TrialStore store(path("attempts.db"));
  const Recipe recipe = test::recipe("belly-flat-regrasp");
  const auto version = store.save_recipe(recipe);
  const auto cycle_id = store.start_cycle(version, 30);
  sim::SimRig rig(recipe, 1);
  std::map<int, long> attempts;
  std::map<int, long> succeeded;
  std::optional<std::pair<std::int64_t, TrialRecord>> regrasped;
  for (int i = 0; i < 12; ++i) {
    const auto id = store.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
    TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    const Classification verdict = classify_trial(record, recipe.signals);
    attempts[record.attempts()]++;
    if (verdict.outcome == TrialOutcome::kS) succeeded[record.attempts()]++;
    store.complete_trial(id, record, verdict, analyse_traces(record, recipe.signals));
    if (record.attempts() > 1 && !regrasped) regrasped.emplace(id, std::move(record));
  }
  ASSERT_TRUE(regrasped.has_value()) << "no trial regrasped";
  const auto& [id, record] = *regrasped;
  const auto detail = store.trial(id);
  ASSERT_TRUE(detail.has_value());
  EXPECT_EQ(detail->summary.attempts, record.attempts());
  ASSERT_EQ(detail->released_attempts.size(), record.released_attempts.size());
  for (std::size_t k = 0; k < record.released_attempts.size(); ++k) {
    const AttemptRecord& written = record.released_attempts[k];
    const db::StoredAttempt& read = detail->released_attempts[k];
    EXPECT_EQ(read.attempt, written.attempt);
    EXPECT_EQ(read.strategy, to_string(written.strategy));
    EXPECT_EQ(read.failed_cups, written.failed_cups);
    EXPECT_EQ(read.reason, written.reason);
    EXPECT_EQ(read.next_change, written.next_change);
    EXPECT_NE(read.plan_json.find("frames"), std::string::npos);
    ASSERT_EQ(read.events.size(), written.phases.size());
    for (const PhaseMarker& m : read.events) EXPECT_EQ(m.attempt, written.attempt);
    ASSERT_EQ(read.traces.size(), 3u);
    std::size_t samples = 0;
    for (const auto& t : read.traces) samples += t.vacuum_pa.size();
    EXPECT_EQ(samples, written.vacuum.size());
  }
  // The trial's own events and traces are the final attempt's.
  ASSERT_EQ(detail->events.size(), record.phases.size());
  for (const PhaseMarker& m : detail->events) EXPECT_EQ(m.attempt, record.attempts());
  std::size_t final_samples = 0;
  for (const auto& t : detail->traces) final_samples += t.vacuum_pa.size();
  EXPECT_EQ(final_samples, record.vacuum.size());
  ASSERT_TRUE(detail->payload.has_value());
  // Read without traces (the plant record): the same attempts and events, no
  // sampled signal decoded.
  const auto bare = store.trial(id, db::TrialTraces::kSkip);
  ASSERT_TRUE(bare.has_value());
  EXPECT_TRUE(bare->traces.empty());
  EXPECT_FALSE(bare->payload.has_value());
  EXPECT_EQ(bare->plan_json, detail->plan_json);
  EXPECT_EQ(bare->cloud_preview.size(), detail->cloud_preview.size());
  EXPECT_EQ(bare->events.size(), detail->events.size());
  ASSERT_EQ(bare->released_attempts.size(), detail->released_attempts.size());
  for (std::size_t k = 0; k < bare->released_attempts.size(); ++k) {
    EXPECT_TRUE(bare->released_attempts[k].traces.empty());
    EXPECT_EQ(bare->released_attempts[k].events.size(), detail->released_attempts[k].events.size());
    EXPECT_EQ(bare->released_attempts[k].plan_json, detail->released_attempts[k].plan_json);
  }
  // Reclassifying reads the final attempt's signals.
  const auto signals = store.trial_signals(id);
  ASSERT_TRUE(signals.has_value());
  EXPECT_EQ(signals->record.vacuum.size(), record.vacuum.size());
  // The stats count trials per number of attempts, and successes among them.
  const auto rows = store.stats(db::StatsGroup::kRecipe);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].attempts, attempts);
  EXPECT_EQ(rows[0].succeeded_after, succeeded);
  long within = 0;
  for (int k = 1; k <= 3; ++k) {
    within += succeeded[k];
    EXPECT_DOUBLE_EQ(rows[0].success_within(k).rate, within / 12.0) << k;
  }
  const std::string csv = store.export_csv();
  EXPECT_NE(csv.find(",attempts,kind,jumps\n"), std::string::npos);
}

TEST_F(TrialStoreTest, TheWriterMakesOneRowPerTrialHoweverManyAttemptsItTakes) {
  const Recipe recipe = test::recipe("belly-flat-regrasp");
  {
    db::TrialWriter writer(path("wr.db"));
    sim::SimRig rig(recipe, 1);
    CycleRunner runner(rig.cycle, rig.cell.ports().clock);
    writer.begin_cycle(recipe, 8).get();
    runner.run(recipe, 8, 0, &writer);
    writer.end_cycle("completed");
    writer.flush();
  }
  db::TrialStore store(path("wr.db"));
  EXPECT_EQ(store.count_trials(), 8);
  EXPECT_EQ(store.count_trials("completed"), 8);
  const auto rows = store.stats(db::StatsGroup::kRecipe);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].trials, 8);
  EXPECT_GT(rows[0].attempts.rbegin()->first, 1) << "no trial of 8 regrasped";
}

// A trial's start is the time the cycle began it, also when the writer gets to
// it late (here: another connection holds the write lock meanwhile) and writes
// the start on its own (nothing queued behind it to merge with).
TEST_F(TrialStoreTest, AStartWrittenLateKeepsTheTimeTheCycleBeganTheTrial) {
  const Recipe recipe = test::recipe("belly-flat-regrasp");
  db::TrialWriter writer(path("late.db"));
  writer.begin_cycle(recipe, 1).get();
  writer.flush();
  SQLite::Database other(path("late.db").string(), SQLite::OPEN_READWRITE);
  other.exec("BEGIN IMMEDIATE");
  const std::string before = utc_now();
  writer.on_phase(1, PhaseMarker{Phase::kCapture, 0.0, 0.0, 1});
  const std::string after = utc_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  other.exec("COMMIT");
  writer.flush();
  const std::string started = other.execAndGet("SELECT started_utc FROM trials").getString();
  EXPECT_GE(started, before);
  EXPECT_LE(started, after) << "the start is the time it was written, 300 ms late";
}

TEST_F(TrialStoreTest, AFileFromBeforeTheAccessSchemaSplitKeepsItsUsers) {
  {
    db::AccessStore before(path("old.db"), db::PasswordCost::minimum());
    before.add_user("olga", "correct horse", db::Role::kOperator);
  }
  {  // the trial store alone no longer touches the access tables
    db::TrialStore store(path("old.db"));
    SQLite::Database raw(path("old.db").string());
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM users").getInt(), 1);
  }
  db::AccessStore after(path("old.db"), db::PasswordCost::minimum());
  ASSERT_TRUE(after.user("olga").has_value());
  EXPECT_EQ(after.user("olga")->role, db::Role::kOperator);
  EXPECT_TRUE(after.check_password("olga", "correct horse").has_value());
}

TEST_F(TrialStoreTest, TheTrialStoreAloneMakesNoAccessTables) {
  db::TrialStore store(path("trials-only.db"));
  SQLite::Database raw(path("trials-only.db").string());
  EXPECT_FALSE(raw.tableExists("users"));
  EXPECT_FALSE(raw.tableExists("sessions"));
}

TEST_F(TrialStoreTest, CorruptFileIsAnIoErrorAndStaysUntouched) {
  std::ofstream(path("junk.db")) << std::string(4096, 'x');
  const auto before = fs::file_size(path("junk.db"));
  EXPECT_THROW(db::TrialStore store(path("junk.db")), IoError);
  EXPECT_EQ(fs::file_size(path("junk.db")), before);
}

TEST_F(TrialStoreTest, RecipeEditsMakeNewVersions) {
  db::TrialStore store(path("r.db"));
  Recipe recipe = test::recipe("belly-rolling");
  const auto v1 = store.save_recipe(recipe);
  EXPECT_EQ(store.save_recipe(recipe), v1);  // unchanged: same version
  recipe.gripper.spacing_m = 0.16;
  const auto v2 = store.save_recipe(recipe);
  EXPECT_NE(v1, v2);
  const auto latest = store.recipe_by_name("belly-rolling");
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->version_id, v2);
  EXPECT_EQ(latest->version, 2);
  EXPECT_DOUBLE_EQ(latest->recipe.gripper.spacing_m, 0.16);
  recipe.gripper.spacing_m = 5.0;
  EXPECT_THROW(store.save_recipe(recipe), InvalidInput);
  EXPECT_EQ(store.recipe_by_name("belly-rolling")->version_id, v2);  // nothing written
}

TEST_F(TrialStoreTest, TrialsRoundTripWithTracesEventsAndStats) {
  db::TrialStore store(path("t.db"));
  const Recipe recipe = test::recipe("belly-flat");
  const auto version = store.save_recipe(recipe);
  const auto cycle_id = store.start_cycle(version, 3);
  sim::SimRig rig(recipe, 1);
  PickCycle& cycle = rig.cycle;
  std::size_t cup0_samples = 0;
  std::map<std::string, long> verdicts;
  for (int i = 0; i < 3; ++i) {
    const auto id = store.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
    EXPECT_EQ(store.count_trials("running"), 1);
    const TrialRecord record = cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    for (const auto& s : record.vacuum) cup0_samples += s.cup == 0 ? 1 : 0;
    const Classification verdict = classify_trial(record, recipe.signals);
    verdicts[std::string(to_string(verdict.outcome))]++;
    store.complete_trial(id, record, verdict, analyse_traces(record, recipe.signals));
  }
  store.end_cycle(cycle_id, "completed");
  EXPECT_EQ(store.count_trials("completed"), 3);
  SQLite::Database raw(path("t.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM traces").getInt(), 9);
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM events").getInt(), 27);
  SQLite::Statement blob(raw, "SELECT samples, sample_rate_hz FROM traces WHERE cup = 0");
  std::size_t decoded = 0;
  int rows_read = 0;
  while (blob.executeStep()) {
    decoded += db::decode_f32le(blob.getColumn(0).getString()).size();
    EXPECT_NEAR(blob.getColumn(1).getDouble(), 500.0, 1.0);
    ++rows_read;
  }
  EXPECT_EQ(rows_read, 3);
  EXPECT_GT(cup0_samples, 0u);
  EXPECT_EQ(decoded, cup0_samples);
  const auto rows = store.stats(db::StatsGroup::kStrategy);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].group, "flat");
  EXPECT_EQ(rows[0].trials, 3);
  // Each class as the classifier said it, not only their sum.
  EXPECT_EQ(rows[0].s, verdicts["S"]);
  EXPECT_EQ(rows[0].fl, verdicts["FL"]);
  EXPECT_EQ(rows[0].fm, verdicts["FM"]);
  EXPECT_EQ(rows[0].fml, verdicts["FML"]);
  const auto detail = store.trial(1);
  ASSERT_TRUE(detail.has_value());
  EXPECT_EQ(detail->traces.size(), 3u);
  EXPECT_EQ(detail->events.size(), 9u);
  EXPECT_EQ(detail->events.front().phase, Phase::kCapture);
  EXPECT_NE(detail->plan_json.find("frames"), std::string::npos);
  const std::string csv = store.export_csv();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
}

TEST_F(TrialStoreTest, StoredSignalsClassifyAsTheRecordDidAndNewVerdictsKeepTheCounts) {
  db::TrialStore store(path("s.db"));
  const Recipe recipe = test::recipe("belly-flat");
  const auto version = store.save_recipe(recipe);
  const auto cycle_id = store.start_cycle(version, 4);
  sim::SimRig rig(recipe, 9);
  std::vector<std::pair<std::int64_t, TrialRecord>> written;
  for (int i = 0; i < 4; ++i) {
    const auto id = store.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
    const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    store.complete_trial(id, record, classify_trial(record, recipe.signals),
                         analyse_traces(record, recipe.signals));
    written.emplace_back(id, record);
  }
  for (const auto& [id, record] : written) {
    const auto stored = store.trial_signals(id);
    ASSERT_TRUE(stored.has_value());
    ASSERT_TRUE(stored->has_payload);
    EXPECT_EQ(stored->record.payload.size(), record.payload.size());
    EXPECT_EQ(stored->record.vacuum.size(), record.vacuum.size());
    EXPECT_DOUBLE_EQ(stored->record.expected_mass_kg, record.expected_mass_kg);
    ASSERT_TRUE(record.plan.has_value());
    ASSERT_TRUE(store.trial(id)->plan_time_s.has_value());
    EXPECT_NEAR(*store.trial(id)->plan_time_s, record.plan->timing.total_ms / 1000.0, 1e-9);
    const Recipe ran = store.recipe_version(stored->recipe_version_id);
    const Classification again = classify_trial(stored->record, ran.signals);
    const Classification first = classify_trial(record, recipe.signals);
    EXPECT_EQ(again.outcome, first.outcome) << id;
    EXPECT_EQ(again.reason, first.reason) << id;
    EXPECT_EQ(stored->outcome, std::string(to_string(first.outcome)));
  }
  EXPECT_THROW(store.recipe_version(12345), NotFound);

  // Two new verdicts: the trials and the counts change together.
  Classification fml;
  fml.outcome = TrialOutcome::kFML;
  fml.reason = "test";
  store.write_reclassified({{written[0].first, fml}, {written[1].first, fml}});
  EXPECT_EQ(store.trial(written[0].first)->summary.outcome, "FML");
  EXPECT_EQ(store.trial(written[1].first)->summary.reason, "test");
  SQLite::Database raw(path("s.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT coalesce(sum(n), 0) FROM outcome_counts WHERE outcome = 'FML'")
                .getInt(),
            raw.execAndGet("SELECT count(*) FROM trials WHERE outcome = 'FML'").getInt());
  EXPECT_EQ(
      raw.execAndGet("SELECT count(*) FROM trials WHERE outcome = 'FML'").getInt(),
      2 + static_cast<int>(std::count_if(written.begin() + 2, written.end(), [&](const auto& w) {
        return classify_trial(w.second, recipe.signals).outcome == TrialOutcome::kFML;
      })));
}

TEST_F(TrialStoreTest, ListingFiltersAndPagesByKeyset) {
  db::TrialStore store(path("p.db"));
  const Recipe flat = test::recipe("belly-flat");
  const Recipe rolling = test::recipe("belly-rolling");
  const auto vf = store.save_recipe(flat);
  const auto vr = store.save_recipe(rolling);
  const auto cycle = store.start_cycle(vf, 25);
  TrialRecord record;
  record.end = TrialEnd::kCompleted;
  for (int i = 0; i < 25; ++i) {
    const Recipe& r = i % 5 == 0 ? rolling : flat;
    const auto id =
        store.begin_trial(cycle, i % 5 == 0 ? vr : vf, r, static_cast<std::uint64_t>(i));
    Classification verdict;
    verdict.outcome = i % 3 == 0 ? TrialOutcome::kFL : TrialOutcome::kS;
    store.complete_trial(id, record, verdict, TrialAnalytics{});
  }
  std::vector<std::int64_t> seen;
  std::optional<std::int64_t> before;
  do {
    const db::TrialPage page = store.list_trials({}, before, 10);
    for (const auto& t : page.trials) seen.push_back(t.id);
    before = page.next_before_id;
  } while (before);
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_TRUE(std::is_sorted(seen.rbegin(), seen.rend()));
  db::TrialFilter only_rolling;
  only_rolling.strategy = "rolling";
  EXPECT_EQ(store.list_trials(only_rolling, std::nullopt, 100).trials.size(), 5u);
  db::TrialFilter failures;
  failures.outcome = "FL";
  failures.recipe = "belly-flat";
  // FL where i % 3 == 0, flat where i % 5 != 0: 3, 6, 9, 12, 18, 21, 24.
  const auto flat_failures = store.list_trials(failures, std::nullopt, 100).trials;
  ASSERT_EQ(flat_failures.size(), 7u);
  for (const auto& t : flat_failures) {
    EXPECT_EQ(t.outcome, "FL");
    EXPECT_EQ(t.recipe, "belly-flat");
    EXPECT_EQ(t.trial_index % 3, 0);
  }
  db::TrialFilter future;
  future.from_utc = "2999";
  EXPECT_TRUE(store.list_trials(future, std::nullopt, 10).trials.empty());
  EXPECT_THROW(store.list_trials({}, std::nullopt, 0), InvalidInput);
  EXPECT_FALSE(store.trial(9999).has_value());
}

TEST_F(TrialStoreTest, InterruptedTrialsAreAbortedAtTheNextOpen) {
  {
    db::TrialStore store(path("i.db"));
    const Recipe recipe = test::recipe("belly-flat");
    const auto version = store.save_recipe(recipe);
    store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
  }  // the process "dies" with the trial running
  {
    // A query or a CLI command opening the file meanwhile leaves the trial
    // alone: it may belong to a cell that is running.
    db::TrialStore reader(path("i.db"));
    EXPECT_EQ(reader.count_trials("running"), 1);
  }
  {
    // The next run's writer; its own trial is cut short after some samples.
    db::TrialStore store(path("i.db"), {}, db::Recovery::kAbortInterrupted);
    const Recipe recipe = test::recipe("belly-flat");
    const auto version = store.save_recipe(recipe);
    const auto id = store.begin_trial(store.start_cycle(version, 1), version, recipe, 0);
    std::vector<VacuumSample> batch;
    for (int k = 0; k < 100; ++k) {
      for (std::uint8_t c = 0; c < 3; ++c)
        batch.push_back({k * 0.002, c, 1000.0f * static_cast<float>(k)});
    }
    store.append_samples(id, batch);
    store.append_samples(id, batch);
  }
  db::TrialStore reopened(path("i.db"), {}, db::Recovery::kAbortInterrupted);
  EXPECT_EQ(reopened.count_trials("running"), 0);
  EXPECT_EQ(reopened.count_trials("aborted"), 2);
  const auto partial = reopened.trial(2);
  ASSERT_TRUE(partial.has_value());
  EXPECT_EQ(partial->summary.outcome, "aborted");
  ASSERT_EQ(partial->traces.size(), 3u);
  EXPECT_EQ(partial->traces[0].vacuum_pa.size(), 200u);
}

TEST_F(TrialStoreTest, WriterThreadLogsEveryTrialOfACycle) {
  const Recipe recipe = test::recipe("belly-rolling");
  std::map<std::string, long> verdicts;  // what the writer reported, per class
  {
    db::TrialWriter writer(path("w.db"));
    std::vector<db::WrittenTrial> reported;  // on the writer thread, read after flush()
    writer.on_written([&](const db::WrittenTrial& t) { reported.push_back(t); });
    sim::SimRig rig(recipe, 1);
    CycleRunner runner(rig.cycle, rig.cell.ports().clock);
    const std::int64_t cycle_id = writer.begin_cycle(recipe, 5).get();
    EXPECT_GT(cycle_id, 0);
    runner.run(recipe, 5, 0, &writer);
    writer.end_cycle("completed");
    writer.flush();
    EXPECT_EQ(writer.written(), 5u);
    ASSERT_EQ(reported.size(), 5u);
    for (std::size_t i = 0; i < reported.size(); ++i) {
      EXPECT_EQ(reported[i].cycle_id, cycle_id);
      EXPECT_EQ(reported[i].index, i);
      EXPECT_GT(reported[i].id, 0);
      verdicts[std::string(to_string(reported[i].verdict.outcome))]++;
    }
    // Partial-trace batches may be dropped at full simulation speed; trials never.
  }
  db::TrialStore store(path("w.db"));
  EXPECT_EQ(store.count_trials("completed"), 5);
  EXPECT_EQ(store.list_trials({}, std::nullopt, 10).trials.front().trial_index, 4);
  const auto cycle = store.cycle(1);
  ASSERT_TRUE(cycle);
  EXPECT_EQ(cycle->recipe, "belly-rolling");
  EXPECT_EQ(cycle->requested_trials, 5);
  EXPECT_EQ(cycle->completed, 5);
  EXPECT_EQ(cycle->s, verdicts["S"]);
  EXPECT_EQ(cycle->fl, verdicts["FL"]);
  EXPECT_EQ(cycle->fm, verdicts["FM"]);
  EXPECT_EQ(cycle->fml, verdicts["FML"]);
  EXPECT_EQ(cycle->end_reason, "completed");
  EXPECT_FALSE(store.cycle(2));
}

TEST_F(TrialStoreTest, DeletedRecipesLeaveTheCatalogueButKeepTheirVersions) {
  db::TrialStore store(path("c.db"));
  Recipe flat = test::recipe("belly-flat");
  store.save_recipe(flat);
  store.save_recipe(test::recipe("belly-rolling"));
  flat.gripper.spacing_m = 0.16;
  store.save_recipe(flat);
  ASSERT_EQ(store.recipes().size(), 2u);
  const auto latest = store.recipe_by_name("belly-flat");
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->version, 2);
  EXPECT_EQ(store.recipe(latest->id)->version_id, latest->version_id);
  EXPECT_EQ(store.recipe_versions(latest->id).size(), 2u);

  EXPECT_TRUE(store.delete_recipe(latest->id));
  EXPECT_FALSE(store.delete_recipe(latest->id));  // already gone
  EXPECT_FALSE(store.recipe(latest->id));
  EXPECT_FALSE(store.recipe_by_name("belly-flat"));
  EXPECT_EQ(store.recipes().size(), 1u);
  EXPECT_EQ(store.recipe_versions(latest->id).size(), 2u);  // trials still name them

  store.save_recipe(flat);  // the same name again brings it back, same version
  EXPECT_EQ(store.recipe_by_name("belly-flat")->version_id, latest->version_id);
  EXPECT_EQ(store.recipes().size(), 2u);
}

TEST_F(TrialStoreTest, WriterReportsAnUnopenableDatabase) {
  std::ofstream(path("junk.db")) << std::string(4096, 'x');
  EXPECT_THROW(db::TrialWriter writer(path("junk.db")), IoError);
}

TEST_F(TrialStoreTest, AFullDiskFailsTheWriteCleanlyAndKeepsWhatWasWritten) {
  db::StoreLimits limits;
  limits.max_size_bytes = 256 * 1024;  // room for a few trials of 3 × ~4500 samples
  db::TrialStore store(path("full.db"), limits);
  const Recipe recipe = test::recipe("belly-flat");
  const auto version = store.save_recipe(recipe);
  const auto cycle_id = store.start_cycle(version, 100);
  sim::SimRig rig(recipe, 1);
  PickCycle& cycle = rig.cycle;
  int written = 0;
  bool full = false;
  for (int i = 0; i < 100 && !full; ++i) {
    const TrialRecord record = cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    try {
      const auto id = store.begin_trial(cycle_id, version, recipe, static_cast<std::uint64_t>(i));
      store.complete_trial(id, record, classify_trial(record, recipe.signals),
                           analyse_traces(record, recipe.signals));
      ++written;
    } catch (const IoError& e) {
      full = true;
      EXPECT_NE(std::string(e.what()).find("full"), std::string::npos) << e.what();
    }
  }
  ASSERT_TRUE(full);
  EXPECT_GT(written, 0);
  EXPECT_EQ(store.count_trials("completed"), written);
  SQLite::Database raw(path("full.db").string());
  EXPECT_EQ(raw.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM traces").getInt(), 3 * written);
}

/// What trying to write to `file` did: 0 an IoError naming the file, 1 the
/// write went through, 2 any other error.
int try_to_write(const fs::path& file) {
  try {
    db::TrialStore store(file);
    store.save_recipe(test::recipe("belly-flat"));
    return 1;
  } catch (const IoError& e) {
    return std::string(e.what()).find(file.filename().string()) != std::string::npos ? 0 : 2;
  } catch (...) {
    return 2;
  }
}

/// Sets or clears the immutable attribute (chattr +i), which even root cannot
/// write through. False where the filesystem or the capabilities refuse it.
bool set_immutable(const fs::path& file, bool on) {
  const int fd = ::open(file.c_str(), O_RDONLY);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (ok) {
    flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
    ok = ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return ok;
}

/// Runs try_to_write in a child process that has given up root for `nobody`;
/// -1 where there is no such user or the child could not drop its rights.
int try_to_write_as_nobody(const fs::path& file) {
  const passwd* nobody = ::getpwnam("nobody");
  if (nobody == nullptr) return -1;
  const uid_t uid = nobody->pw_uid;
  const gid_t gid = nobody->pw_gid;
  const pid_t child = ::fork();
  if (child == 0) {
    if (::setgid(gid) != 0 || ::setuid(uid) != 0) ::_exit(100);
    ::_exit(try_to_write(file));
  }
  int status = 0;
  if (child < 0 || ::waitpid(child, &status, 0) != child || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status) == 100 ? -1 : WEXITSTATUS(status);
}

TEST_F(TrialStoreTest, AReadOnlyFileIsAClearErrorAndUnchanged) {
  { db::TrialStore store(path("ro.db")); }
  fs::permissions(path("ro.db"),
                  fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const auto before = fs::file_size(path("ro.db"));
  int result = -1;
  if (geteuid() != 0) {
    result = try_to_write(path("ro.db"));
  } else if (set_immutable(path("ro.db"), true)) {
    // Root (as in CI) writes through permissions, but not through +i.
    result = try_to_write(path("ro.db"));
    EXPECT_TRUE(set_immutable(path("ro.db"), false));
  } else {
    // The filesystem has no immutable flag: the check runs as `nobody`, in a
    // directory it may enter.
    fs::permissions(dir_, fs::perms::others_exec | fs::perms::others_read, fs::perm_options::add);
    result = try_to_write_as_nobody(path("ro.db"));
    if (result < 0) GTEST_SKIP() << "neither chattr +i nor setuid(nobody) is possible here";
  }
  EXPECT_EQ(result, 0) << (result == 1 ? "wrote to a read-only file"
                                       : "not an IoError naming the file");
  EXPECT_EQ(fs::file_size(path("ro.db")), before);
}

TEST(StatsGroup, Names) {
  EXPECT_EQ(db::stats_group_from_string("day"), db::StatsGroup::kDay);
  EXPECT_THROW(db::stats_group_from_string("colour"), InvalidInput);
}

}  // namespace
}  // namespace pickcell
