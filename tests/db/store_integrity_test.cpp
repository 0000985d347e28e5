// A damaged database file is refused before anything writes to it.

#include "pickcell/db/store_integrity.hpp"

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "corrupt_db.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class StoreIntegrity : public test::TempDirTest {};

TEST_F(StoreIntegrity, ASoundFilePassesBothChecks) {
  { db::TrialStore store(file("ok.db")); }
  EXPECT_TRUE(db::check_integrity(file("ok.db"), db::IntegrityDepth::kQuick).ok());
  EXPECT_TRUE(db::check_integrity(file("ok.db"), db::IntegrityDepth::kFull).ok());
  // Reopening a sound file after the check works as before.
  db::TrialStore again(file("ok.db"));
  EXPECT_EQ(again.schema_version(), db::kSchemaVersion);
}

TEST_F(StoreIntegrity, ADamagedFileIsRefusedByEveryOpenerAndLeftUnchanged) {
  const fs::path db = file("bad.db");
  ASSERT_NO_FATAL_FAILURE(test::write_corrupt_trial_db(db));
  {
    // The damage is real: SQLite's own full check fails on it.
    SQLite::Database raw(db.string(), SQLite::OPEN_READONLY);
    EXPECT_NE(raw.execAndGet("PRAGMA integrity_check").getString(), "ok");
  }
  const std::string before = test::file_bytes(db);

  try {
    db::TrialStore store(db);
    FAIL() << "opened a damaged file";
  } catch (const db::CorruptDatabase& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.db"));
    EXPECT_THAT(e.what(), HasSubstr("damaged"));
    EXPECT_THAT(e.what(), HasSubstr("pickcell db check"));
  }
  EXPECT_THROW(db::TrialStore(db, {}, db::Recovery::kAbortInterrupted), db::CorruptDatabase);
  EXPECT_THROW(db::TrialWriter writer(db), db::CorruptDatabase);
  EXPECT_THROW(db::AccessStore access(db, db::PasswordCost::minimum()), db::CorruptDatabase);
  EXPECT_EQ(test::file_bytes(db), before) << "something wrote to the damaged file";
}

// The check runs once per file and process while the file is unchanged (the
// server opens it for several stores); damage after that is still caught, even
// when the modification time is set back.
TEST_F(StoreIntegrity, AFileDamagedAfterItPassedIsCheckedAgain) {
  const fs::path db = file("later.db");
  test::write_trial_db(db);
  { db::TrialStore reopened(db); }  // passes, and is remembered as passed
  const auto size = fs::file_size(db);
  const auto mtime = fs::last_write_time(db);
  ASSERT_NO_FATAL_FAILURE(test::damage_trial_db(db));
  fs::last_write_time(db, mtime);
  ASSERT_EQ(fs::file_size(db), size);
  EXPECT_THROW(db::TrialStore again(db), db::CorruptDatabase);
}

TEST_F(StoreIntegrity, TheChecksListSqlitesProblems) {
  const fs::path db = file("bad.db");
  ASSERT_NO_FATAL_FAILURE(test::write_corrupt_trial_db(db));
  const std::string before = test::file_bytes(db);
  const db::IntegrityReport quick = db::check_integrity(db, db::IntegrityDepth::kQuick);
  ASSERT_FALSE(quick.ok());
  EXPECT_THAT(quick.problems.front(), HasSubstr("out of range"));
  const db::IntegrityReport full = db::check_integrity(db, db::IntegrityDepth::kFull);
  ASSERT_FALSE(full.ok());
  // The full check finds what the quick one does, and goes on from there.
  EXPECT_EQ(full.problems.front(), quick.problems.front());
  EXPECT_GE(full.problems.size(), quick.problems.size());
  for (const std::string& line : full.problems) {
    EXPECT_EQ(line.find('\n'), std::string::npos) << "one problem a line";
    EXPECT_NE(line.rfind("*** in database", 0), 0u) << "no SQLite header lines";
  }
  EXPECT_EQ(db::check_integrity(db, db::IntegrityDepth::kFull, 1).problems.size(), 1u);
  EXPECT_EQ(test::file_bytes(db), before);
}

TEST_F(StoreIntegrity, NotADatabaseOrNoFileIsAnIoErrorThatCreatesNothing) {
  std::ofstream(file("junk.db")) << std::string(4096, 'x');
  try {
    db::check_integrity(file("junk.db"), db::IntegrityDepth::kFull);
    FAIL() << "checked a file that is not a database";
  } catch (const db::CorruptDatabase&) {
    FAIL() << "not a database is not a damaged database";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot open"));
  }
  EXPECT_THROW(db::check_integrity(file("missing.db"), db::IntegrityDepth::kFull), IoError);
  EXPECT_FALSE(fs::exists(file("missing.db")));
  // An empty file is a new database: opening it creates the schema.
  std::ofstream(file("empty.db")).close();
  EXPECT_EQ(db::TrialStore(file("empty.db")).schema_version(), db::kSchemaVersion);
}

}  // namespace
}  // namespace pickcell
