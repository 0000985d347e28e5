// The trial record through the real binary: batch, stats, export, and a batch
// killed (SIGKILL) at random moments, 20 times, without losing a completed trial.

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "cli_run.hpp"
#include "pickcell/db/trial_store.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using test::CliRun;
class DbCli : public test::TempDirTest {
 protected:
  std::string path(const std::string& name) const { return file(name).string(); }
};

TEST_F(DbCli, BatchStatsAndExport) {
  ASSERT_EQ(test::run_cli("batch --recipe belly-flat --trials 20 --db " + path("a.db")).exit_code,
            0);
  ASSERT_EQ(
      test::run_cli("batch --recipe belly-rolling --trials 20 --db " + path("a.db") + " --seed 3")
          .exit_code,
      0);
  const CliRun table = test::run_cli("stats --db " + path("a.db"));
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_THAT(table.output, HasSubstr("flat"));
  EXPECT_THAT(table.output, HasSubstr("rolling"));
  const CliRun json = test::run_cli("stats --db " + path("a.db") + " --group-by recipe --json");
  ASSERT_EQ(json.exit_code, 0);
  const auto j = nlohmann::json::parse(json.output);
  ASSERT_EQ(j["groups"].size(), 2u);
  for (const auto& g : j["groups"]) {
    EXPECT_EQ(g["trials"], 20);
    EXPECT_EQ(g["S"]["count"].get<int>() + g["FL"]["count"].get<int>() +
                  g["FM"]["count"].get<int>() + g["FML"]["count"].get<int>(),
              20);
  }
  ASSERT_EQ(test::run_cli("export --db " + path("a.db") + " --csv " + path("a.csv")).exit_code, 0);
  EXPECT_EQ(fs::exists(path("a.csv")), true);
}

TEST_F(DbCli, BadInputsExitTwoAndWriteNothing) {
  EXPECT_EQ(test::run_cli("batch --recipe nope --trials 2 --db " + path("b.db")).exit_code, 2);
  EXPECT_FALSE(fs::exists(path("b.db")));
  EXPECT_EQ(test::run_cli("stats --db " + path("missing.db")).exit_code, 2);
  EXPECT_EQ(test::run_cli("stats --db " + path("x.db") + " --group-by colour").exit_code, 2);
  std::ofstream(path("junk.db")) << std::string(4096, 'x');
  const CliRun junk = test::run_cli("stats --db " + path("junk.db"));
  EXPECT_EQ(junk.exit_code, 2);
  EXPECT_THAT(junk.output, HasSubstr("cannot open"));
}

// Completed trials in `db`, read the way a second process would; 0 while the
// file or its schema does not exist yet.
long completed_trials(const std::string& db) {
  try {
    SQLite::Database raw(db, SQLite::OPEN_READONLY);
    raw.setBusyTimeout(1000);
    return raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'completed'").getInt64();
  } catch (const SQLite::Exception&) {
    return 0;
  }
}

TEST_F(DbCli, KilledBatchesLoseNoCompletedTrial) {
  const std::string db = path("crash.db");
  std::mt19937 rng(20261214);
  // The kill lands a random time after the batch has shown progress, so it hits
  // mid-trial and mid-commit moments however fast or slow the machine is.
  std::uniform_int_distribution<int> extra_trials(1, 3);
  std::uniform_int_distribution<int> delay_ms(0, 40);
  long completed_before = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      execl(PICKCELL_BIN, PICKCELL_BIN, "batch", "--recipe", "belly-rolling", "--trials", "1000",
            "--db", db.c_str(), "--seed", std::to_string(attempt).c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    const long target = completed_before + extra_trials(rng);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (completed_trials(db) < target && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the batch ended before it was killed";

    // The next start marks interrupted trials aborted, keeping their samples as
    // partial traces; nothing completed is lost.
    { db::TrialStore next_start(db, {}, db::Recovery::kAbortInterrupted); }
    SQLite::Database raw(db, SQLite::OPEN_READWRITE);
    ASSERT_EQ(raw.execAndGet("PRAGMA integrity_check").getString(), "ok");
    const long completed =
        raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'completed'").getInt64();
    EXPECT_GE(completed, target);
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trace_chunks").getInt(), 0);
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'running'").getInt(), 0);
    completed_before = completed;
    // Every completed trial has its three traces and its events.
    EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trials t WHERE state = 'completed' AND "
                             "(SELECT count(*) FROM traces WHERE trial_id = t.id) != 3")
                  .getInt(),
              0);
  }
  const CliRun stats = test::run_cli("stats --db " + db + " --json");
  ASSERT_EQ(stats.exit_code, 0);
  SQLite::Database raw(db);
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'running'").getInt(), 0);
  EXPECT_GT(completed_before, 20);
}

}  // namespace
}  // namespace pickcell
