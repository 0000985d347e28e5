// `pickcell db check`, and every command refusing a damaged database file:
// exit 2, a message that says so, and the file left byte for byte as it was.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "corrupt_db.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using ::testing::HasSubstr;
using ::testing::Not;

/// run_cli under `timeout`: a serve that wrongly started would otherwise run forever.
CliRun run_with_timeout(const std::string& args) { return test::run_cli(args, "timeout 60 "); }

class DbCheck : public test::TempDirTest {
 protected:
  std::string path(const std::string& name) const { return file(name).string(); }
};

TEST_F(DbCheck, ASoundFileIsOkAndUnchanged) {
  ASSERT_EQ(test::run_cli("batch --recipe belly-flat --trials 3 --db " + path("a.db")).exit_code,
            0);
  const std::string before = test::file_bytes(path("a.db"));
  const CliRun check = test::run_cli("db check --db " + path("a.db"));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_EQ(check.output, "ok\n");
  EXPECT_EQ(test::file_bytes(path("a.db")), before);
}

TEST_F(DbCheck, ADamagedFileGetsItsProblemsListed) {
  ASSERT_NO_FATAL_FAILURE(test::write_corrupt_trial_db(path("bad.db")));
  const std::string before = test::file_bytes(path("bad.db"));
  const CliRun check = test::run_cli("db check --db " + path("bad.db"));
  EXPECT_EQ(check.exit_code, 2) << check.output;
  EXPECT_THAT(check.output, HasSubstr("integrity_check found"));
  EXPECT_THAT(check.output, HasSubstr("out of range"));
  EXPECT_THAT(check.output, Not(HasSubstr("*** in database")));  // one problem a line
  EXPECT_EQ(test::file_bytes(path("bad.db")), before);
}

TEST_F(DbCheck, MissingOrNotADatabaseExitsTwoAndCreatesNothing) {
  const CliRun missing = test::run_cli("db check --db " + path("missing.db"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("no such database"));
  EXPECT_FALSE(fs::exists(path("missing.db")));
  std::ofstream(path("junk.db")) << std::string(4096, 'x');
  const CliRun junk = test::run_cli("db check --db " + path("junk.db"));
  EXPECT_EQ(junk.exit_code, 2);
  EXPECT_THAT(junk.output, HasSubstr("cannot open"));
  EXPECT_EQ(test::run_cli("db check").exit_code, 2);  // --db is required
}

TEST_F(DbCheck, StatsBatchAndServeRefuseADamagedFileAndWriteNothing) {
  ASSERT_NO_FATAL_FAILURE(test::write_corrupt_trial_db(path("bad.db")));
  const std::string before = test::file_bytes(path("bad.db"));
  for (const std::string& command : {"stats --db " + path("bad.db"),
                                     "batch --recipe belly-flat --trials 2 --db " + path("bad.db"),
                                     "export --db " + path("bad.db") + " --csv " + path("out.csv"),
                                     "token create --name t --role viewer --db " + path("bad.db"),
                                     "serve --port 0 --db " + path("bad.db")}) {
    const CliRun refused = run_with_timeout(command);
    EXPECT_EQ(refused.exit_code, 2) << command << "\n" << refused.output;
    EXPECT_THAT(refused.output, HasSubstr("the trial database is damaged")) << command;
    EXPECT_THAT(refused.output, HasSubstr("pickcell db check")) << command;
    EXPECT_EQ(test::file_bytes(path("bad.db")), before) << command << " wrote to the damaged file";
  }
  EXPECT_FALSE(fs::exists(path("out.csv")));
}

}  // namespace
}  // namespace pickcell
