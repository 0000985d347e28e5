// `pickcell plant-sink` through the real binary: bad flags and config exit 2
// with the reason; unreachable sides are named and retried, and SIGINT stops it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "child_process.hpp"
#include "cli_run.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using ::testing::HasSubstr;

class PlantSinkCli : public test::TempDirTest {};

TEST_F(PlantSinkCli, BadFlagsExit2WithTheReason) {
  struct Case {
    std::string args, says;
  };
  const std::vector<Case> cases = {
      {"--postgres 'host=db'", "--mqtt is required"},
      {"--mqtt broker:1883 --postgres 'host=db'", "is not a broker URI"},
      {"--mqtt tcp://broker:99999 --postgres 'host=db'", "is not a broker URI"},
      {"--mqtt http://broker:80 --postgres 'host=db'", "is not a broker URI"},
      {"--mqtt tcp://broker:1883", "--postgres is required"},
      {"--mqtt tcp://broker:1883 --postgres '  '", "--postgres is required"},
      {"--mqtt tcp://broker:1883 --postgres 'host'", "--postgres is not a conninfo"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --batch 0", "--batch must be"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --group 'a/b'", "--group must be"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --metrics-port -5", "--metrics-port"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --batch many", "batch"},
      {"--mqtt tcp://broker:1883 --mqtt-ca /etc/hostname --postgres 'host=db'",
       "--mqtt-ca needs an ssl://"},
      {"--mqtt ssl://broker:8883 --mqtt-ca /nonexistent.pem --postgres 'host=db'",
       "cannot be read"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --queue 0", "--queue must be 1 to 1000000"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --queue 1000001",
       "--queue must be 1 to 1000000"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --queue 100", "queue must hold at least"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --queue lots", "queue"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --linger-ms -1",
       "--linger-ms must be 0 to 10000"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --linger-ms 10001",
       "--linger-ms must be 0 to 10000"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --spool-sync fast",
       "--spool-sync must be normal or full"},
      {"--mqtt tcp://broker:1883 --postgres 'host=db' --spool-sync FULL",
       "--spool-sync must be normal or full"},
  };
  for (const Case& c : cases) {
    const auto run = test::run_cli("plant-sink " + c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.output;
    EXPECT_THAT(run.output, HasSubstr(c.says)) << c.args;
  }
}

TEST_F(PlantSinkCli, BadConfigFileExit2AndFlagsWinOverIt) {
  {
    std::ofstream(file("unknown.json")) << R"({"mqtt": "tcp://b:1883", "postgress": "host=db"})";
    const auto run = test::run_cli("plant-sink --config " + file("unknown.json").string());
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_THAT(run.output, HasSubstr("unknown key \"postgress\""));
  }
  {
    std::ofstream(file("type.json"))
        << R"({"mqtt": "tcp://b:1883", "postgres": "host=db", "batch": "x"})";
    const auto run = test::run_cli("plant-sink --config " + file("type.json").string());
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_THAT(run.output, HasSubstr("batch must be an integer"));
  }
  {
    std::ofstream(file("broken.json")) << R"({"mqtt": )";
    EXPECT_EQ(test::run_cli("plant-sink --config " + file("broken.json").string()).exit_code, 2);
  }
  EXPECT_EQ(test::run_cli("plant-sink --config " + file("none.json").string()).exit_code, 2);
  for (const auto& [key_value, says] : std::vector<std::pair<std::string, std::string>>{
           {R"("spool_sync": "fast")", "spool_sync must be \"normal\" or \"full\""},
           {R"("spool_sync": 1)", "spool_sync must be a string"},
           {R"("queue": 0)", "queue = 0 is out of range"},
           {R"("linger_ms": 10001)", "linger_ms = 10001 is out of range"}}) {
    std::ofstream(file("key.json"))
        << R"({"mqtt": "tcp://b:1883", "postgres": "host=db", )" << key_value << "}";
    const auto run = test::run_cli("plant-sink --config " + file("key.json").string());
    EXPECT_EQ(run.exit_code, 2) << key_value;
    EXPECT_THAT(run.output, HasSubstr(says)) << key_value;
  }
  // The file's bad URI is overridden by the flag; the flag's bad batch is not in the file.
  std::ofstream(file("bad_uri.json")) << R"({"mqtt": "nonsense", "postgres": "host=db"})";
  const auto run = test::run_cli("plant-sink --config " + file("bad_uri.json").string() +
                                 " --mqtt tcp://b:1883 --batch 0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("--batch must be"));
}

TEST_F(PlantSinkCli, UnreachableBrokerAndDatabaseAreNamedAndRetriedUntilSigint) {
  const unsigned short broker = test::free_loopback_port();
  const unsigned short database = test::free_loopback_port();
  const auto run =
      test::run_cli("plant-sink --mqtt tcp://127.0.0.1:" + std::to_string(broker) +
                        " --postgres 'host=127.0.0.1 port=" + std::to_string(database) +
                        " connect_timeout=1' --metrics-port 0 --client-id cli-test --spool " +
                        file("cli.spool").string(),
                    "timeout --preserve-status -s INT 3 ");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("broker tcp://127.0.0.1:" + std::to_string(broker) +
                                    " unreachable (no broker answers there); retrying in"));
  EXPECT_THAT(run.output, HasSubstr("database unreachable: "));
  EXPECT_THAT(run.output, HasSubstr("/metrics on http://127.0.0.1:"));
  EXPECT_THAT(run.output, HasSubstr("stopped; 0 received"));
  // Retried, with a growing wait: more than one attempt each in 3 s, far from a busy loop.
  const auto count = [&](const std::string& what) {
    long n = 0;
    for (auto at = run.output.find(what); at != std::string::npos;
         at = run.output.find(what, at + 1))
      ++n;
    return n;
  };
  EXPECT_GE(count("unreachable (no broker answers there)"), 2);
  EXPECT_LE(count("unreachable (no broker answers there)"), 12);
  EXPECT_FALSE(std::filesystem::exists(file("cli.spool")));  // empty: removed at the stop
}

// --queue, --linger-ms and --spool-sync win over the file: its queue of 10
// is under a batch (exit 2) until --queue replaces it, and the spool's
// synchronous level, read back from SQLite, is the flag's.
TEST_F(PlantSinkCli, QueueLingerAndSpoolSyncFlagsWinOverTheFile) {
  const unsigned short port = test::free_loopback_port();
  std::ofstream(file("sink.json"))
      << R"({"mqtt": "tcp://127.0.0.1:)" << port << R"(", "postgres": "host=127.0.0.1 port=1", )"
      << R"("metrics_port": -1, "queue": 10, "linger_ms": 50, )"
      << R"("spool_sync": "normal", "spool": ")" << file("s.spool").string() << R"("})";
  const std::string config = "plant-sink --config " + file("sink.json").string();
  const auto small = test::run_cli(config, "timeout 20 ");
  EXPECT_EQ(small.exit_code, 2) << small.output;
  EXPECT_THAT(small.output, HasSubstr("queue must hold at least one batch"));
  // The file says normal. SIGINT after 3 s, not sooner: a loaded machine
  // may take a second to start it, and a signal before its handler kills it.
  const auto flags = test::run_cli(config + " --queue 500 --spool-sync full --linger-ms 10000",
                                   "timeout --preserve-status -s INT 3 ");
  EXPECT_EQ(flags.exit_code, 0) << flags.output;
  EXPECT_THAT(flags.output, HasSubstr("spool " + file("s.spool").string() + ", synchronous=FULL"));
  const auto bad = test::run_cli(config + " --queue 500 --linger-ms 10001", "timeout 20 ");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("--linger-ms must be 0 to 10000"));
}

// The spool is opened before anything connects: a path it cannot use is an
// exit 2 with the reason, from a flag or the config file, and a file that is
// not a spool is left as it was.
TEST_F(PlantSinkCli, AnUnusableSpoolExits2WithTheReason) {
  const std::string sides =
      "--mqtt tcp://127.0.0.1:1 --postgres 'host=127.0.0.1 port=1' "
      "--metrics-port -1 --spool ";
  struct Case {
    std::string spool, says;
  };
  std::ofstream(file("notes.txt")) << std::string(600, 'n');
  const std::vector<Case> cases = {
      {file("no/such/dir/s.spool").string(), "it cannot be opened"},
      {dir_.string(), "is a directory"},
      {file("notes.txt").string(), "is not a plant-sink spool"},
  };
  for (const Case& c : cases) {
    const auto run = test::run_cli("plant-sink " + sides + c.spool, "timeout 20 ");
    EXPECT_EQ(run.exit_code, 2) << c.spool << "\n" << run.output;
    EXPECT_THAT(run.output, HasSubstr("pickcell plant-sink: spool " + c.spool)) << run.output;
    EXPECT_THAT(run.output, HasSubstr(c.says)) << run.output;
  }
  EXPECT_EQ(test::read_text(file("notes.txt")), std::string(600, 'n'));
  std::ofstream(file("spool.json"))
      << R"({"mqtt": "tcp://127.0.0.1:1", "postgres": "host=db", )"
      << R"("metrics_port": -1, "spool": ")" << file("none/s.spool").string() << R"("})";
  const auto run =
      test::run_cli("plant-sink --config " + file("spool.json").string(), "timeout 20 ");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("it cannot be opened"));
}

}  // namespace
}  // namespace pickcell
