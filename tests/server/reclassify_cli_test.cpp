// `pickcell reclassify` and `pickcell sim --classify` through the real binary.

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "pcb_trial_records.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"
#include "pickcell/db/trial_store.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using test::CliRun;
using ::testing::HasSubstr;
class ReclassifyCli : public test::TempDirTest {
 protected:
  std::string path(const std::string& name) const { return file(name).string(); }
};

std::map<long, std::string> outcomes(const std::string& db) {
  SQLite::Database raw(db);
  SQLite::Statement q(raw, "SELECT id, outcome FROM trials WHERE state = 'completed' ORDER BY id");
  std::map<long, std::string> out;
  while (q.executeStep()) out[q.getColumn(0).getInt64()] = q.getColumn(1).getString();
  return out;
}

/// The outcome counts the stats read, against the trials themselves.
void expect_counts_match_trials(const std::string& db) {
  SQLite::Database raw(db);
  SQLite::Statement q(raw,
                      "SELECT t.outcome, t.n, coalesce(c.n, 0) FROM "
                      "(SELECT outcome, count(*) AS n FROM trials WHERE state = 'completed' "
                      "GROUP BY outcome) t LEFT JOIN (SELECT outcome, sum(n) AS n FROM "
                      "outcome_counts GROUP BY outcome) c ON c.outcome = t.outcome");
  int rows = 0;
  while (q.executeStep()) {
    EXPECT_EQ(q.getColumn(1).getInt64(), q.getColumn(2).getInt64()) << q.getColumn(0).getString();
    ++rows;
  }
  EXPECT_GT(rows, 0);
}

TEST_F(ReclassifyCli, RestoresTamperedVerdictsInOneWriteAndReportsWhatChanged) {
  const std::string db = path("r.db");
  ASSERT_EQ(
      test::run_cli("batch --recipe belly-flat --trials 30 --db " + db + " --seed 2").exit_code, 0);
  const auto original = outcomes(db);
  ASSERT_EQ(original.size(), 30u);
  {
    // Three trials with a wrong verdict, one of them from "before payload traces".
    SQLite::Database raw(db, SQLite::OPEN_READWRITE);
    raw.exec(
        "UPDATE trials SET outcome = CASE outcome WHEN 'FM' THEN 'FL' ELSE 'FM' END, "
        "reason = 'old' WHERE id IN (2, 5, 7)");
    raw.exec("DELETE FROM payload_traces WHERE trial_id = 7");
  }
  const auto tampered = outcomes(db);

  const CliRun dry = test::run_cli("reclassify --db " + db + " --dry-run");
  ASSERT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_THAT(dry.output, HasSubstr("30 trials read"));
  EXPECT_THAT(dry.output, HasSubstr("2 with a new outcome"));
  EXPECT_THAT(dry.output, HasSubstr("1 left as they were"));
  EXPECT_THAT(dry.output, HasSubstr("nothing written"));
  EXPECT_EQ(outcomes(db), tampered);

  const CliRun real = test::run_cli("reclassify --db " + db + " --verbose");
  ASSERT_EQ(real.exit_code, 0) << real.output;
  EXPECT_THAT(real.output, HasSubstr("trial 2 ("));
  EXPECT_THAT(real.output, HasSubstr("trial 5 ("));
  EXPECT_THAT(real.output, HasSubstr(tampered.at(2) + " -> " + original.at(2)));
  auto expected = original;
  expected[7] = tampered.at(7);  // left alone: no payload to judge a double lift from
  EXPECT_EQ(outcomes(db), expected);
  expect_counts_match_trials(db);

  // Nothing left to change.
  const CliRun again = test::run_cli("reclassify --db " + db);
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_THAT(again.output, HasSubstr("0 with a new outcome"));
}

/// A pcb trial as the cell stores it: test::pcb_record's attempts and
/// chambers (held on the second attempt, carried at `carry_pa`), the robot's
/// payload at 100 Hz reading `lifted_kg` from the held lift on, and one board
/// expected at 40 g.
TrialRecord weighed_pcb_record(std::uint64_t index, float carry_pa, float lifted_kg) {
  TrialRecord r = test::pcb_record(index, carry_pa);
  for (PhaseMarker& m : r.phases)
    if (m.phase == Phase::kLift) m.attempt = 2;  // the held attempt's lift
  r.expected_mass_kg = 0.04;
  for (int k = 0; k <= 1250; ++k) {
    const double t = r.start_s + 0.01 * k;
    const bool up = t >= r.start_s + 1.9 && t <= r.start_s + 11.5;
    r.payload.push_back({t, up ? lifted_kg : 0.0f});
  }
  return r;
}

Classification stored_as(TrialOutcome outcome) {
  Classification v;
  v.outcome = outcome;
  v.reason = "as stored";
  return v;
}

// Smart-cup trials are classified again too: one stored FL that held and was
// carried (S), one stored S with two boards' payload (FML), one stored as
// its signals say, unchanged, and one stored before payload traces, whose S
// is still judged from its attempts.
TEST_F(ReclassifyCli, CorrectsStoredPcbTrialsFromTheirAttemptsChambersAndPayload) {
  const std::string db = path("pcb.db");
  const Recipe recipe = test::pcb_recipe();
  {
    db::TrialStore store(db);
    const auto version = store.save_recipe(recipe);
    const auto cycle = store.start_cycle(version, 4);
    const TrialRecord held = weighed_pcb_record(0, 2500.0f, 0.041f);
    const TrialRecord two_boards = weighed_pcb_record(1, 2500.0f, 0.075f);
    const TrialRecord agrees = weighed_pcb_record(2, 2500.0f, 0.039f);
    TrialRecord unweighed = test::pcb_record(3, 2500.0f);
    // What the classifier makes of them now.
    ASSERT_EQ(pcb::classify_smart_cup_trial(held, recipe.smart_cup).outcome, TrialOutcome::kS);
    ASSERT_EQ(pcb::classify_smart_cup_trial(two_boards, recipe.smart_cup).outcome,
              TrialOutcome::kFML);
    const std::vector<std::pair<const TrialRecord*, Classification>> rows = {
        {&held, stored_as(TrialOutcome::kFL)},
        {&two_boards, stored_as(TrialOutcome::kS)},
        {&agrees, pcb::classify_smart_cup_trial(agrees, recipe.smart_cup)},
        {&unweighed, stored_as(TrialOutcome::kFM)}};
    for (const auto& [record, verdict] : rows) {
      const auto id = store.begin_trial(cycle, version, recipe, record->index);
      store.complete_trial(id, *record, verdict, {});
    }
  }
  const auto before = outcomes(db);
  ASSERT_EQ(before.size(), 4u);

  const CliRun r = test::run_cli("reclassify --db " + db + " --verbose");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 trials read, 1 unchanged, 3 with a new outcome"));
  EXPECT_THAT(r.output, HasSubstr("FL      -> S"));
  EXPECT_THAT(r.output, HasSubstr("S       -> FML"));
  EXPECT_THAT(r.output, HasSubstr("FM      -> S"));
  const auto after = outcomes(db);
  const auto id = [&](int k) { return std::next(before.begin(), k)->first; };
  EXPECT_EQ(after.at(id(0)), "S");
  EXPECT_EQ(after.at(id(1)), "FML");
  EXPECT_EQ(after.at(id(2)), before.at(id(2)));
  EXPECT_EQ(after.at(id(3)), "S");
  expect_counts_match_trials(db);

  // A stored FML without a payload cannot be judged again: it stays.
  {
    SQLite::Database raw(db, SQLite::OPEN_READWRITE);
    raw.exec("UPDATE trials SET outcome = 'FML' WHERE id = " + std::to_string(id(3)));
  }
  const CliRun again = test::run_cli("reclassify --db " + db);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("0 with a new outcome"));
  EXPECT_THAT(again.output, HasSubstr("1 left as they were"));
  EXPECT_EQ(outcomes(db).at(id(3)), "FML");
}

TEST_F(ReclassifyCli, FiltersByRecipeAndDay) {
  const std::string db = path("f.db");
  ASSERT_EQ(
      test::run_cli("batch --recipe belly-rolling --trials 5 --db " + db + " --seed 4").exit_code,
      0);
  EXPECT_THAT(test::run_cli("reclassify --db " + db + " --recipe belly-flat").output,
              HasSubstr("0 trials read"));
  EXPECT_THAT(test::run_cli("reclassify --db " + db + " --recipe belly-rolling").output,
              HasSubstr("5 trials read"));
  EXPECT_THAT(test::run_cli("reclassify --db " + db + " --to 2000-01-01").output,
              HasSubstr("0 trials read"));
  EXPECT_THAT(test::run_cli("reclassify --db " + db + " --from 2000-01-01 --to 2999-12-31").output,
              HasSubstr("5 trials read"));
}

TEST_F(ReclassifyCli, BadInputIsExitTwoWithAMessage) {
  const std::string db = path("b.db");
  ASSERT_EQ(test::run_cli("batch --recipe belly-flat --trials 2 --db " + db).exit_code, 0);
  for (const std::string& args :
       {"reclassify --db " + path("missing.db"), "reclassify --db " + db + " --from 2026-13-01",
        "reclassify --db " + db + " --from yesterday",
        "reclassify --db " + db + " --from 2026-12-14 --to 2026-12-01",
        std::string("reclassify")}) {
    const CliRun r = test::run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args;
  }
}

TEST(SimClassify, JsonGivesTheClassifiedCountsAndTheConfusion) {
  const CliRun r =
      test::run_cli("sim --recipe belly-flat --trials 40 --seed 5 --speed max --json --classify");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  int classified = 0;
  for (const char* c : {"S", "FL", "FM", "FML", "aborted"})
    classified += j["classified"][c].get<int>();
  EXPECT_EQ(classified, 40);
  // Each confusion row sums to the simulator's count of that class, and each
  // column to the classifier's.
  std::map<std::string, int> columns;
  for (const auto& [truth, row] : j["confusion"].items()) {
    int sum = 0;
    for (const auto& [verdict, n] : row.items()) {
      sum += n.get<int>();
      columns[verdict] += n.get<int>();
    }
    if (truth != "none") {
      EXPECT_EQ(sum, j["outcomes"][truth].get<int>()) << truth;
    }
  }
  for (const auto& [verdict, n] : columns) EXPECT_EQ(n, j["classified"][verdict].get<int>());
  // Without the flag, the object is as before.
  const auto plain = nlohmann::json::parse(
      test::run_cli("sim --recipe belly-flat --trials 3 --seed 5 --json").output);
  EXPECT_FALSE(plain.contains("classified"));
}

}  // namespace
}  // namespace pickcell
