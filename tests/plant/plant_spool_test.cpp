// The sink's durable spool on its own: order, bytes kept as they came, what
// survives a process killed mid-stream, one owner at a time, and files it
// must refuse or leave alone.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/plant_sink/sink_options.hpp"
#include "pickcell/server/plant_sink/spool.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using plant::Spool;
using ::testing::HasSubstr;

class PlantSpool : public test::TempDirTest {
 protected:
  static std::string message(const std::function<void()>& f) {
    try {
      f();
    } catch (const IoError& e) {
      return e.what();
    }
    return "no error";
  }
};

// The default spool is per broker session, so two runs of one client id
// against two brokers (tests side by side, two plants on one host) never
// meet in one file; $STATE_DIRECTORY (systemd) is where it goes.
TEST(PlantSpoolPath, TheDefaultNamesTheClientIdAndTheBroker) {
  auto spool_of = [](const std::string& uri, const std::string& given = "") {
    plant::SinkOptions o;
    o.mqtt_uri = uri;
    o.postgres = "host=db";
    o.client_id = "sink-1";
    o.spool = given;
    plant::validate_sink_options(o);
    return o.spool.string();
  };
  unsetenv("STATE_DIRECTORY");
  EXPECT_EQ(spool_of("tcp://broker.plant:1883"), "./sink-1.broker.plant.1883.spool");
  EXPECT_EQ(spool_of("tcp://broker.plant:1884"), "./sink-1.broker.plant.1884.spool");
  EXPECT_EQ(spool_of("ssl://[::1]:8883"), "./sink-1.___1_.8883.spool");
  EXPECT_EQ(spool_of("tcp://b:1883", "/var/spool/s.db"), "/var/spool/s.db");
  setenv("STATE_DIRECTORY", "/var/lib/plant-sink:/var/lib/other", 1);
  EXPECT_EQ(spool_of("tcp://b:1883"), "/var/lib/plant-sink/sink-1.b.1883.spool");
  unsetenv("STATE_DIRECTORY");
}

TEST_F(PlantSpool, KeepsRecordsInOrderByteForByteUntilRemoved) {
  const std::string binary("a\0b\xff{", 5);
  {
    Spool spool(file("s.spool"));
    EXPECT_EQ(spool.size(), 0);
    EXPECT_EQ(spool.oldest_received_unix_ms(), -1);
    for (int i = 0; i < 10; ++i)
      spool.append("pickcell/s/a/l/c/trial/" + std::to_string(i), binary + std::to_string(i),
                   1000 + i);
    EXPECT_EQ(spool.size(), 10);
    EXPECT_EQ(spool.oldest_received_unix_ms(), 1000);
    const auto first = spool.front(4);
    ASSERT_EQ(first.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(first[static_cast<std::size_t>(i)].topic,
                "pickcell/s/a/l/c/trial/" + std::to_string(i));
      EXPECT_EQ(first[static_cast<std::size_t>(i)].payload, binary + std::to_string(i));
      EXPECT_EQ(first[static_cast<std::size_t>(i)].received_unix_ms, 1000 + i);
    }
    spool.remove_through(first.back().id);
    EXPECT_EQ(spool.size(), 6);
    EXPECT_EQ(spool.oldest_received_unix_ms(), 1004);
    spool.append("late", "", 2000);  // an empty payload is a record too
    EXPECT_EQ(spool.front(100).size(), 7u);
    EXPECT_EQ(spool.front(100).back().topic, "late");
  }
  // Closed with records in it: the file stays, and a reopen has them all.
  ASSERT_TRUE(std::filesystem::exists(file("s.spool")));
  Spool again(file("s.spool"));
  EXPECT_EQ(again.size(), 7);
  const auto all = again.front(100);
  EXPECT_EQ(all.front().topic, "pickcell/s/a/l/c/trial/4");
  EXPECT_EQ(all.back().payload, "");
  again.remove_through(all.back().id);
  EXPECT_EQ(again.size(), 0);
}

// The durability asked for is the one SQLite has in force (PRAGMA
// synchronous is per connection: read back on the spool's own).
TEST_F(PlantSpool, SpoolSyncFullIsInForceAndNormalIsTheDefault) {
  {
    Spool normal(file("normal.spool"));
    EXPECT_EQ(normal.synchronous(), "NORMAL");
  }
  Spool full(file("full.spool"), plant::SpoolSync::kFull);
  EXPECT_EQ(full.synchronous(), "FULL");
  full.append("t", "p", 1);  // and it still stores
  EXPECT_EQ(full.front(1).at(0).payload, "p");
  full.remove_through(full.front(1).back().id);
  EXPECT_EQ(plant::spool_sync_from("full"), plant::SpoolSync::kFull);
  EXPECT_EQ(plant::spool_sync_from("normal"), plant::SpoolSync::kNormal);
  EXPECT_FALSE(plant::spool_sync_from("FULL").has_value());
  EXPECT_FALSE(plant::spool_sync_from("").has_value());
}

TEST_F(PlantSpool, AnEmptySpoolLeavesNoFileBehind) {
  { Spool spool(file("empty.spool")); }
  EXPECT_FALSE(std::filesystem::exists(file("empty.spool")));
  {
    Spool spool(file("drained.spool"));
    spool.append("t", "p", 1);
    spool.remove_through(spool.front(1).back().id);
  }
  EXPECT_FALSE(std::filesystem::exists(file("drained.spool")));
  EXPECT_FALSE(std::filesystem::exists(file("drained.spool-wal")));
}

// What the callback appended and returned from is there after SIGKILL: the
// child appends, tells the parent how many returned, and is killed while
// still appending.
TEST_F(PlantSpool, EveryAppendThatReturnedSurvivesSigkill) {
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fds[0]);
    try {
      Spool spool(file("killed.spool"));
      for (long i = 1;; ++i) {
        spool.append("pickcell/s/a/l/c/trial/" + std::to_string(i), std::string(300, 'x'), i);
        if (write(pipe_fds[1], &i, sizeof i) != sizeof i) _exit(3);
      }
    } catch (...) {
      _exit(4);
    }
  }
  close(pipe_fds[1]);
  long acknowledged = 0, i = 0;
  while (acknowledged < 500 && read(pipe_fds[0], &i, sizeof i) == sizeof i) acknowledged = i;
  kill(child, SIGKILL);
  // The child may have appended more before the signal landed; drain the pipe.
  int status = 0;
  waitpid(child, &status, 0);
  while (read(pipe_fds[0], &i, sizeof i) == sizeof i) acknowledged = i;
  close(pipe_fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(acknowledged, 500);
  Spool spool(file("killed.spool"));
  ASSERT_GE(spool.size(), acknowledged);  // one more may have committed unreported
  ASSERT_LE(spool.size(), acknowledged + 1);
  const auto all = spool.front(static_cast<int>(spool.size()));
  for (long k = 0; k < acknowledged; ++k)
    ASSERT_EQ(all[static_cast<std::size_t>(k)].received_unix_ms, k + 1);
  spool.remove_through(all.back().id);
}

TEST_F(PlantSpool, ASecondOwnerIsRefusedWhileTheFirstHasIt) {
  Spool first(file("busy.spool"));
  first.append("t", "p", 1);
  EXPECT_THAT(message([&] { Spool second(file("busy.spool")); }),
              HasSubstr("in use by another process"));
  // The refusal touched nothing of the owner's.
  EXPECT_EQ(first.size(), 1);
  first.remove_through(first.front(1).back().id);
}

TEST_F(PlantSpool, PathsThatAreNoSpoolAreRefusedInWordsAndLeftAlone) {
  EXPECT_THAT(message([&] { Spool s(dir_); }), HasSubstr("is a directory"));
  EXPECT_THAT(message([&] { Spool s(file("no/such/dir/x.spool")); }),
              HasSubstr("cannot be opened"));
  std::ofstream(file("text.spool")) << "this is a text file, long enough to have a header......"
                                       "....................................................";
  EXPECT_THAT(message([&] { Spool s(file("text.spool")); }), HasSubstr("not a plant-sink spool"));
  // Another program's SQLite database: refused, not written to.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file("other.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE users (name TEXT); INSERT INTO users VALUES ('x')",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const auto before = std::filesystem::file_size(file("other.db"));
  EXPECT_THAT(message([&] { Spool s(file("other.db")); }),
              HasSubstr("is not a plant-sink spool (another program's SQLite file)"));
  EXPECT_EQ(std::filesystem::file_size(file("other.db")), before);
  EXPECT_FALSE(std::filesystem::exists(file("other.db-wal")));
}

}  // namespace
}  // namespace pickcell
