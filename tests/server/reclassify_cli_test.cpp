// `pickcell reclassify` and `pickcell sim --classify` through the real binary.

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using test::CliRun;
using ::testing::HasSubstr;
CliRun run(const std::string& args) { return test::run_cli(args); }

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
  ASSERT_EQ(run("batch --recipe belly-flat --trials 30 --db " + db + " --seed 2").exit_code, 0);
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

  const CliRun dry = run("reclassify --db " + db + " --dry-run");
  ASSERT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_THAT(dry.output, HasSubstr("30 trials read"));
  EXPECT_THAT(dry.output, HasSubstr("2 with a new outcome"));
  EXPECT_THAT(dry.output, HasSubstr("1 left as they were"));
  EXPECT_THAT(dry.output, HasSubstr("nothing written"));
  EXPECT_EQ(outcomes(db), tampered);

  const CliRun real = run("reclassify --db " + db + " --verbose");
  ASSERT_EQ(real.exit_code, 0) << real.output;
  EXPECT_THAT(real.output, HasSubstr("trial 2 ("));
  EXPECT_THAT(real.output, HasSubstr("trial 5 ("));
  EXPECT_THAT(real.output, HasSubstr(tampered.at(2) + " -> " + original.at(2)));
  auto expected = original;
  expected[7] = tampered.at(7);  // left alone: no payload to judge a double lift from
  EXPECT_EQ(outcomes(db), expected);
  expect_counts_match_trials(db);

  // Nothing left to change.
  const CliRun again = run("reclassify --db " + db);
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_THAT(again.output, HasSubstr("0 with a new outcome"));
}

TEST_F(ReclassifyCli, FiltersByRecipeAndDay) {
  const std::string db = path("f.db");
  ASSERT_EQ(run("batch --recipe belly-rolling --trials 5 --db " + db + " --seed 4").exit_code, 0);
  EXPECT_THAT(run("reclassify --db " + db + " --recipe belly-flat").output,
              HasSubstr("0 trials read"));
  EXPECT_THAT(run("reclassify --db " + db + " --recipe belly-rolling").output,
              HasSubstr("5 trials read"));
  EXPECT_THAT(run("reclassify --db " + db + " --to 2000-01-01").output, HasSubstr("0 trials read"));
  EXPECT_THAT(run("reclassify --db " + db + " --from 2000-01-01 --to 2999-12-31").output,
              HasSubstr("5 trials read"));
}

TEST_F(ReclassifyCli, BadInputIsExitTwoWithAMessage) {
  const std::string db = path("b.db");
  ASSERT_EQ(run("batch --recipe belly-flat --trials 2 --db " + db).exit_code, 0);
  for (const std::string& args :
       {"reclassify --db " + path("missing.db"), "reclassify --db " + db + " --from 2026-13-01",
        "reclassify --db " + db + " --from yesterday",
        "reclassify --db " + db + " --from 2026-12-14 --to 2026-12-01",
        std::string("reclassify")}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args;
  }
}

TEST(SimClassify, JsonGivesTheClassifiedCountsAndTheConfusion) {
  const CliRun r =
      run("sim --recipe belly-flat --trials 40 --seed 5 --speed max --json --classify");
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
    if (truth != "none") EXPECT_EQ(sum, j["outcomes"][truth].get<int>()) << truth;
  }
  for (const auto& [verdict, n] : columns) EXPECT_EQ(n, j["classified"][verdict].get<int>());
  // Without the flag, the object is as before.
  const auto plain =
      nlohmann::json::parse(run("sim --recipe belly-flat --trials 3 --seed 5 --json").output);
  EXPECT_FALSE(plain.contains("classified"));
}

}  // namespace
}  // namespace pickcell
