// The plant sink against a real Mosquitto and a real PostgreSQL 15: records
// stored once, duplicates skipped, a sink restarted without loss, two sinks
// sharing the load, bad messages dropped, unreachable sides retried.

#include "pickcell/server/plant_sink/plant_sink.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <fstream>
#include <functional>
#include <memory>
#include <pqxx/pqxx>
#include <sstream>
#include <thread>

#include "eventually.hpp"
#include "mosquitto_broker.hpp"
#include "pickcell/db/wilson.hpp"
#include "postgres_server.hpp"
#include "test_certificates.hpp"
#include "trial_publisher.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::eventually;

fs::path suite_dir(const std::string& what) {
  return fs::temp_directory_path() / ("pickcell-plant-" + what + "-" + std::to_string(getpid()));
}

class PlantSinkTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { postgres_ = new test::PostgresServer(suite_dir("pg")); }
  static void TearDownTestSuite() {
    delete postgres_;
    postgres_ = nullptr;
  }

  void SetUp() override {
    dir_ = suite_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "broker");
    database_ = "t" + std::to_string(++databases_);
    pqxx::connection admin(postgres_->conninfo());
    pqxx::nontransaction(admin).exec("CREATE DATABASE " + database_);
  }
  void TearDown() override {
    broker_.reset();
    fs::remove_all(dir_);
  }

  plant::SinkOptions options(const std::string& client_id = "sink-a") const {
    plant::SinkOptions o;
    o.mqtt_uri = broker_->uri();
    o.postgres = postgres_->conninfo(database_);
    o.client_id = client_id;
    o.metrics_port = 0;
    o.batch = 50;
    o.backoff_min = 50ms;
    o.backoff_max = 400ms;
    o.spool = dir_ / (client_id + ".spool");
    plant::validate_sink_options(o);
    return o;
  }
  long query_long(const std::string& sql) const {
    pqxx::connection c(postgres_->conninfo(database_));
    pqxx::nontransaction w(c);
    return w.exec1(sql)[0].as<long>();
  }
  long rows() const { return query_long("SELECT count(*) FROM plant_trials"); }
  static bool connected(const plant::PlantSink& s) {
    return s.stats().broker_connected && s.stats().database_connected;
  }
  /// A cell publishing trials 1 to `n` of "s/a/l/c" in steps of `step`: each
  /// step acknowledged by the broker before `published` says so, then a pause
  /// (so a test can act mid-stream).
  std::thread publish_in_steps(long n, long step, std::chrono::milliseconds pause,
                               std::atomic<long>& published) const {
    return std::thread([uri = broker_->uri(), n, step, pause, &published] {
      test::TrialPublisher publisher(uri);
      for (long id = 1; id <= n; ++id) {
        publisher.publish_trial("s/a/l/c", id);
        if (id % step == 0) {
          publisher.wait_all();
          published = id;
          std::this_thread::sleep_for(pause);
        }
      }
      publisher.wait_all();
      published = n;
    });
  }

  static test::PostgresServer* postgres_;
  static inline int databases_ = 0;
  fs::path dir_;
  std::unique_ptr<test::MosquittoBroker> broker_;
  std::string database_;
};
test::PostgresServer* PlantSinkTest::postgres_ = nullptr;

std::string http_get(unsigned short port, const std::string& target) {
  namespace beast = boost::beast;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({boost::asio::ip::make_address("127.0.0.1"), port});
  beast::http::request<beast::http::empty_body> request{beast::http::verb::get, target, 11};
  beast::http::write(stream, request);
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> response;
  beast::http::read(stream, buffer, response);
  return std::to_string(response.result_int()) + "\n" + response.body();
}

TEST_F(PlantSinkTest, RecordsReachPostgresOnceAndDuplicatesStayOne) {
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  const std::vector<std::string> cells = {"s1/a1/l1/c1", "s1/a1/l1/c2", "s1/a1/l2/c1"};
  for (long id = 1; id <= 60; ++id)
    for (const auto& cell : cells)
      publisher.publish_trial(cell, id, id <= 20 ? "2026-11" : "2026-12");
  // Replays: the first 25 ids of the first cell again, as an outbox would.
  for (long id = 1; id <= 25; ++id)
    publisher.publish_trial(cells[0], id, id <= 20 ? "2026-11" : "2026-12");
  publisher.wait_all();
  ASSERT_TRUE(
      eventually([&] { return sink.stats().inserted + sink.stats().duplicates == 205; }, 10s))
      << sink.metrics_text();
  EXPECT_EQ(sink.stats().inserted, 180);
  EXPECT_EQ(sink.stats().duplicates, 25);
  EXPECT_EQ(sink.stats().bad, 0);
  EXPECT_EQ(rows(), 180);
  EXPECT_EQ(query_long("SELECT count(DISTINCT (cell, trial_id)) FROM plant_trials"), 180);
  // Two months, two partitions.
  EXPECT_EQ(query_long("SELECT count(DISTINCT tableoid) FROM plant_trials"), 2);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_trials_2026_11"), 60);
  // The columns come from the topic and the record; the record is kept whole.
  pqxx::connection c(postgres_->conninfo(database_));
  pqxx::nontransaction w(c);
  const auto row = w.exec1(
      "SELECT site, area, line, recipe, recipe_version, outcome, attempts, record->>'reason', "
      "record->'analytics'->>'leak_class', to_char(started_utc AT TIME ZONE 'UTC', "
      "'YYYY-MM-DD HH24:MI:SS.MS') FROM plant_trials WHERE cell = 's1/a1/l2/c1' AND trial_id = 29");
  const auto expected = test::trial_record(29);
  EXPECT_EQ(row[0].as<std::string>(), "s1");
  EXPECT_EQ(row[2].as<std::string>(), "l2");
  EXPECT_EQ(row[3].as<std::string>(), expected["recipe"].get<std::string>());
  EXPECT_EQ(row[4].as<int>(), expected["recipe_version"].get<int>());
  EXPECT_EQ(row[5].as<std::string>(), expected["outcome"].get<std::string>());
  EXPECT_EQ(row[6].as<int>(), expected["attempts"].get<int>());
  EXPECT_EQ(row[7].as<std::string>(), expected["reason"].get<std::string>());
  EXPECT_EQ(row[8].as<std::string>(), "B");
  std::string started = expected["started_utc"];
  started[10] = ' ';
  started.pop_back();
  EXPECT_EQ(row[9].as<std::string>(), started);
  // /metrics says the same.
  const std::string metrics = http_get(sink.metrics_port(), "/metrics");
  EXPECT_EQ(metrics.substr(0, 4), "200\n");
  EXPECT_NE(metrics.find("pickcell_sink_rows_inserted_total 180\n"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("pickcell_sink_duplicates_total 25\n"), std::string::npos);
  EXPECT_NE(metrics.find("pickcell_sink_connected{side=\"database\"} 1\n"), std::string::npos);
  EXPECT_EQ(http_get(sink.metrics_port(), "/other").substr(0, 4), "404\n");
}

// A record as big as a meat trial's (its cloud preview) is stored compressed
// with lz4, the sink's session setting, and reads back whole.
TEST_F(PlantSinkTest, BigRecordsAreStoredCompressedWithLz4) {
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  auto big = test::trial_record(1);
  nlohmann::json preview = nlohmann::json::array();
  for (int i = 0; i < 600; ++i) preview.push_back({0.001 * i, -0.002 * i, 0.05});
  big["cloud_preview_m"] = preview;
  publisher.publish(test::trial_topic("s/a/l/big", 1), big.dump());
  publisher.wait_all();
  ASSERT_TRUE(eventually([&] { return sink.stats().inserted == 1; }, 10s)) << sink.metrics_text();
  pqxx::connection c(postgres_->conninfo(database_));
  pqxx::nontransaction w(c);
  const auto row = w.exec1(
      "SELECT pg_column_compression(record), jsonb_array_length(record->'cloud_preview_m') "
      "FROM plant_trials WHERE cell = 's/a/l/big'");
  EXPECT_EQ(row[0].as<std::string>(), "lz4");
  EXPECT_EQ(row[1].as<int>(), 600);
}

TEST_F(PlantSinkTest, TableIPerCellAndMonthHasTheCellsWilsonBounds) {
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  for (long id = 1; id <= 80; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.wait_all();
  ASSERT_TRUE(eventually([&] { return sink.stats().inserted == 80; }, 10s));
  // db/PLANT.md's Table I query, for one cell and month and recipe.
  pqxx::connection c(postgres_->conninfo(database_));
  pqxx::nontransaction w(c);
  const auto r = w.exec1(
      "SELECT count(*), count(*) FILTER (WHERE outcome <> 'S'), "
      "plant_wilson_low(count(*) FILTER (WHERE outcome <> 'S'), count(*)), "
      "plant_wilson_high(count(*) FILTER (WHERE outcome <> 'S'), count(*)) "
      "FROM plant_trials WHERE cell = 's/a/l/c' AND state = 'completed' AND recipe = 'belly-flat' "
      "AND started_utc >= '2026-12-01' AND started_utc < '2027-01-01'");
  long n = 0, k = 0;
  for (long id = 1; id <= 80; ++id) {
    const auto rec = test::trial_record(id);
    if (rec["recipe"] != "belly-flat") continue;
    ++n;
    k += rec["outcome"] != "S";
  }
  ASSERT_EQ(r[0].as<long>(), n);
  ASSERT_EQ(r[1].as<long>(), k);
  const db::RateInterval cell = db::wilson_interval(k, n);
  EXPECT_NEAR(r[2].as<double>(), cell.low, 1e-12);
  EXPECT_NEAR(r[3].as<double>(), cell.high, 1e-12);
  // Every example query of db/PLANT.md runs on this schema.
  std::ifstream doc(std::string(PICKCELL_SOURCE_DIR) + "/db/PLANT.md");
  std::stringstream text;
  text << doc.rdbuf();
  const std::string md = text.str();
  int queries = 0;
  for (auto at = md.find("```sql\nSELECT"); at != std::string::npos;
       at = md.find("```sql\nSELECT", at + 1)) {
    const std::string sql = md.substr(at + 7, md.find("```", at + 7) - at - 7);
    EXPECT_NO_THROW(w.exec(sql)) << sql;
    ++queries;
  }
  EXPECT_GE(queries, 5);
  EXPECT_NEAR(w.exec1("SELECT plant_wilson_low(0, 0)")[0].as<double>(), 0.0, 0);
  EXPECT_NEAR(w.exec1("SELECT plant_wilson_high(0, 5)")[0].as<double>(),
              db::wilson_interval(0, 5).high, 1e-12);
}

TEST_F(PlantSinkTest, SinkDestroyedAndRestartedWhilePublishingLosesNothing) {
  auto sink = std::make_unique<plant::PlantSink>(options("sink-restart"));
  ASSERT_TRUE(eventually([&] { return connected(*sink); }, 10s));
  std::atomic<long> published{0};
  std::thread cell = publish_in_steps(600, 50, 20ms, published);
  ASSERT_TRUE(eventually([&] { return published >= 150; }, 20s));
  sink.reset();  // gone mid-stream; its session keeps its share
  const long while_up = rows();
  ASSERT_TRUE(eventually([&] { return published >= 400; }, 20s));
  sink = std::make_unique<plant::PlantSink>(options("sink-restart"));
  cell.join();
  ASSERT_TRUE(eventually([&] { return rows() == 600; }, 20s))
      << rows() << " rows; " << sink->metrics_text();
  EXPECT_GT(while_up, 0);
  EXPECT_LT(while_up, 600);
  EXPECT_EQ(query_long("SELECT count(DISTINCT trial_id) FROM plant_trials"), 600);
  EXPECT_EQ(query_long("SELECT min(trial_id) FROM plant_trials"), 1);
  EXPECT_EQ(query_long("SELECT max(trial_id) FROM plant_trials"), 600);
}

TEST_F(PlantSinkTest, TheCommandStoppedBySigtermAndStartedAgainLosesNothing) {
  const std::vector<std::string> command = {PICKCELL_BIN,     "plant-sink",
                                            "--mqtt",         broker_->uri(),
                                            "--postgres",     postgres_->conninfo(database_),
                                            "--client-id",    "cli-sink",
                                            "--metrics-port", "0",
                                            "--spool",        (dir_ / "cli.spool").string()};
  const fs::path log = dir_ / "sink.log";
  auto subscribed = [&](int times) {
    const std::string text = test::read_text(log);
    int n = 0;
    for (auto at = text.find("subscribed to"); at != std::string::npos;
         at = text.find("subscribed to", at + 1))
      ++n;
    return n >= times;
  };
  pid_t sink = test::spawn(command, log);
  ASSERT_TRUE(eventually([&] { return subscribed(1); }, 10s, 10ms)) << test::read_text(log);
  std::atomic<long> published{0};
  std::thread cell = publish_in_steps(400, 25, 10ms, published);
  ASSERT_TRUE(eventually([&] { return published >= 100; }, 20s));
  test::terminate(sink);  // SIGTERM: stop taking, store what came, exit
  const long stored_at_stop = rows();
  sink = test::spawn(command, log);
  cell.join();
  EXPECT_TRUE(eventually([&] { return rows() == 400; }, 20s, 20ms)) << rows() << " rows";
  test::terminate(sink);
  EXPECT_GT(stored_at_stop, 0);
  EXPECT_TRUE(subscribed(2));
  EXPECT_NE(test::read_text(log).find("session resumed"), std::string::npos);
  EXPECT_EQ(query_long("SELECT count(DISTINCT trial_id) FROM plant_trials"), 400);
}

// The binary as an operator runs it, for the SIGKILL cases: a config file
// for what has no flag (linger, queue), its log, and its /metrics.
class SinkProcess {
 public:
  SinkProcess(std::vector<std::string> command, fs::path log)
      : log_(std::move(log)),
        pid_(test::spawn(command, log_)),
        from_(test::read_text(log_).size()) {}
  ~SinkProcess() { test::terminate(pid_); }
  /// This run's /metrics port, from its log line (0 until it is there).
  unsigned short metrics_port() const {
    const std::string text = test::read_text(log_).substr(from_);
    const std::string key = "/metrics on http://127.0.0.1:";
    const auto at = text.find(key);
    return at == std::string::npos
               ? 0
               : static_cast<unsigned short>(std::stoi(text.substr(at + key.size())));
  }
  /// One value of /metrics; -1 before it answers.
  long metric(const std::string& name) const {
    const unsigned short port = metrics_port();
    if (port == 0) return -1;
    const std::string text = http_get(port, "/metrics");
    const auto at = text.find("\n" + name + " ");
    return at == std::string::npos ? -1 : std::stol(text.substr(at + name.size() + 2));
  }
  void kill_now() {
    test::terminate(pid_, 0ms, SIGKILL);
    pid_ = -1;
  }
  std::string log() const { return test::read_text(log_).substr(from_); }

 private:
  fs::path log_;
  pid_t pid_;
  std::size_t from_;
};

// Issue 14 §4: the sink killed (SIGKILL) and restarted loses nothing. The
// first run batches slowly (a 10 s linger, batches of 5000), so at the kill
// every record it took is acknowledged to the broker and none committed:
// exactly what an in-memory queue would lose. The spool has them; the second
// run stores them first, and the broker sends the rest.
TEST_F(PlantSinkTest, TheCommandKilledWithSigkillWhileRecordsWaitLosesNothing) {
  std::ofstream(dir_ / "slow.json") << R"({"linger_ms": 10000, "batch": 5000, "queue": 5000})";
  std::ofstream(dir_ / "normal.json") << R"({"linger_ms": 20, "batch": 50})";
  auto command = [&](const std::string& config) {
    return std::vector<std::string>{PICKCELL_BIN,     "plant-sink",
                                    "--mqtt",         broker_->uri(),
                                    "--postgres",     postgres_->conninfo(database_),
                                    "--client-id",    "killed-sink",
                                    "--metrics-port", "0",
                                    "--spool",        (dir_ / "killed.spool").string(),
                                    "--config",       (dir_ / config).string()};
  };
  auto first = std::make_unique<SinkProcess>(command("slow.json"), dir_ / "sink.log");
  ASSERT_TRUE(eventually([&] { return first->log().find("subscribed to") != std::string::npos; },
                         10s, 10ms))
      << first->log();
  std::atomic<long> published{0};
  std::thread cell = publish_in_steps(600, 50, 20ms, published);
  ASSERT_TRUE(eventually(
      [&] { return first->metric("pickcell_sink_messages_received_total") >= 150; }, 20s, 10ms))
      << first->log();
  const long taken = first->metric("pickcell_sink_messages_received_total");
  first->kill_now();  // mid-stream, all it took still waiting for its batch
  EXPECT_EQ(rows(), 0) << "the first run committed a batch: the kill proves nothing";
  EXPECT_TRUE(fs::exists(dir_ / "killed.spool"));
  ASSERT_TRUE(eventually([&] { return published >= 400; }, 20s));
  SinkProcess second(command("normal.json"), dir_ / "sink.log");
  cell.join();
  ASSERT_TRUE(eventually([&] { return rows() == 600; }, 20s, 20ms)) << rows() << " rows\n"
                                                                    << second.log();
  EXPECT_GE(taken, 150);
  EXPECT_NE(second.log().find("record(s) received before; storing them first"), std::string::npos)
      << second.log();
  EXPECT_EQ(query_long("SELECT count(DISTINCT trial_id) FROM plant_trials"), 600);
  EXPECT_EQ(query_long("SELECT min(trial_id) FROM plant_trials"), 1);
  EXPECT_EQ(query_long("SELECT max(trial_id) FROM plant_trials"), 600);
  ASSERT_TRUE(eventually([&] { return second.metric("pickcell_sink_queue_depth") == 0; }, 10s));
}

// A batch in flight and a full spool: the test holds a lock on the trials
// table, so the sink's transaction waits inside its INSERT while the spool
// fills to `queue`, paho's delivery waits and the broker keeps the rest.
// Killed like that (the batch read from the spool, never committed) and
// restarted once the lock is gone, every record is stored once.
TEST_F(PlantSinkTest, TheCommandKilledWithABatchInFlightAndAFullSpoolLosesNothing) {
  std::ofstream(dir_ / "small.json") << R"({"batch": 20, "queue": 100, "linger_ms": 5})";
  const std::vector<std::string> command = {PICKCELL_BIN,     "plant-sink",
                                            "--mqtt",         broker_->uri(),
                                            "--postgres",     postgres_->conninfo(database_),
                                            "--client-id",    "full-sink",
                                            "--metrics-port", "0",
                                            "--spool",        (dir_ / "full.spool").string(),
                                            "--config",       (dir_ / "small.json").string()};
  auto first = std::make_unique<SinkProcess>(command, dir_ / "sink.log");
  ASSERT_TRUE(eventually(
      [&] { return first->metric("pickcell_sink_connected{side=\"database\"}") == 1; }, 10s, 10ms))
      << first->log();
  ASSERT_TRUE(eventually([&] { return first->log().find("subscribed to") != std::string::npos; },
                         10s, 10ms));
  pqxx::connection locker(postgres_->conninfo(database_));
  auto lock = std::make_unique<pqxx::work>(locker);
  lock->exec("LOCK TABLE plant_trials IN ACCESS EXCLUSIVE MODE");
  {
    test::TrialPublisher publisher(broker_->uri());
    for (long id = 1; id <= 300; ++id) publisher.publish_trial("s/a/l/c", id);
    publisher.wait_all();
  }
  ASSERT_TRUE(
      eventually([&] { return first->metric("pickcell_sink_queue_depth") == 100; }, 10s, 10ms))
      << first->log();
  std::this_thread::sleep_for(200ms);  // the spool stays at its bound: the broker holds the rest
  EXPECT_EQ(first->metric("pickcell_sink_queue_depth"), 100);
  EXPECT_EQ(first->metric("pickcell_sink_messages_received_total"), 100);
  EXPECT_EQ(first->metric("pickcell_sink_batches_total"), 0);
  first->kill_now();  // its transaction dies with its connection, uncommitted
  lock->abort();
  lock.reset();
  SinkProcess second(command, dir_ / "sink.log");
  ASSERT_TRUE(eventually([&] { return rows() == 300; }, 20s, 20ms)) << rows() << " rows\n"
                                                                    << second.log();
  EXPECT_EQ(query_long("SELECT count(DISTINCT trial_id) FROM plant_trials"), 300);
  EXPECT_NE(second.log().find("holds 100 record(s) received before"), std::string::npos)
      << second.log();
}

// A stop (SIGTERM's path) while the database is down: what was received
// stays in the spool, and the next start stores it.
TEST_F(PlantSinkTest, AStopWithTheDatabaseDownKeepsWhatCameForTheNextStart) {
  plant::SinkOptions o = options("sink-stop");
  o.postgres = postgres_->conninfo(database_ + "_later");
  {
    plant::PlantSink sink(o);
    ASSERT_TRUE(eventually([&] { return sink.stats().broker_connected; }, 10s));
    test::TrialPublisher publisher(broker_->uri());
    for (long id = 1; id <= 30; ++id) publisher.publish_trial("s/a/l/c", id);
    publisher.wait_all();
    ASSERT_TRUE(eventually([&] { return sink.stats().queued == 30; }, 10s)) << sink.metrics_text();
    EXPECT_NE(sink.metrics_text().find("pickcell_sink_queue_depth 30\n"), std::string::npos);
    sink.stop(100ms);
    EXPECT_EQ(sink.stats().inserted, 0);
  }
  ASSERT_TRUE(fs::exists(o.spool));
  {
    pqxx::connection admin(postgres_->conninfo());
    pqxx::nontransaction(admin).exec("CREATE DATABASE " + database_ + "_later");
  }
  {
    plant::PlantSink sink(o);
    ASSERT_TRUE(eventually([&] { return sink.stats().inserted == 30; }, 10s))
        << sink.metrics_text();
    EXPECT_EQ(sink.stats().received, 0);  // from the spool, not the broker
    EXPECT_EQ(sink.stats().queued, 0);
  }
  EXPECT_FALSE(fs::exists(o.spool));  // drained: no file left
}

TEST_F(PlantSinkTest, TwoSinksInOneGroupSplitTheLoadAndStoreEachRecordOnce) {
  plant::PlantSink a(options("sink-a")), b(options("sink-b"));
  ASSERT_TRUE(eventually([&] { return connected(a) && connected(b); }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  for (long id = 1; id <= 400; ++id)
    publisher.publish_trial("s/a/l/c" + std::to_string(id % 4), id);
  publisher.wait_all();
  ASSERT_TRUE(eventually([&] { return rows() == 400; }, 15s));
  std::this_thread::sleep_for(200ms);  // nothing more arrives: no copy went to both
  EXPECT_EQ(a.stats().received + b.stats().received, 400);
  EXPECT_EQ(a.stats().inserted + b.stats().inserted, 400);
  EXPECT_EQ(a.stats().duplicates + b.stats().duplicates, 0);
  // Round robin: each takes a real share (mosquitto alternates; allow skew).
  EXPECT_GT(a.stats().inserted, 100);
  EXPECT_GT(b.stats().inserted, 100);
}

TEST_F(PlantSinkTest, BadMessagesAreCountedAndDroppedWithoutHoldingBackGoodOnes) {
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  auto record = [](long id) { return test::trial_record(id); };
  for (long id = 1; id <= 10; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.publish(test::trial_topic("s/a/l/c", 11), "not json {");
  auto no_start = record(12);
  no_start.erase("started_utc");
  publisher.publish(test::trial_topic("s/a/l/c", 12), no_start.dump());
  publisher.publish("pickcell/s/a/l/c/trial/twelve", record(13).dump());
  auto nul = record(14);
  nul["reason"] = std::string("a\0b", 3);
  publisher.publish(test::trial_topic("s/a/l/c", 14), nul.dump());
  // A date the pattern lets through and PostgreSQL refuses: the database's
  // own refusal, in a batch with good rows.
  auto no_such_day = record(15);
  no_such_day["started_utc"] = "2026-02-31T10:00:00Z";
  publisher.publish(test::trial_topic("s/a/l/c", 15), no_such_day.dump());
  auto wrong_type = record(16);
  wrong_type["attempts"] = "three";
  publisher.publish(test::trial_topic("s/a/l/c", 16), wrong_type.dump());
  for (long id = 17; id <= 26; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.wait_all();
  ASSERT_TRUE(eventually([&] { return sink.stats().inserted == 20 && sink.stats().bad == 6; }, 10s))
      << sink.metrics_text();
  EXPECT_EQ(rows(), 20);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters"), 6);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters WHERE code = 'database'"), 1);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters WHERE code = 'topic'"), 1);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters WHERE code = 'json'"), 2);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters WHERE code = 'field'"), 2);
  // Retained cell documents: the newest per cell and kind (an oee document
  // by its to_utc, so the late 09:00 one does not replace the 10:00 one),
  // and an oee document without its times is a dead letter.
  auto oee = [](const char* to_utc, double availability) {
    return nlohmann::json{{"group_by", "day"},
                          {"from_utc", "2026-12-16T00:00:00.000Z"},
                          {"to_utc", to_utc},
                          {"groups", nlohmann::json::array()},
                          {"availability", availability}}
        .dump();
  };
  publisher.publish("pickcell/s/a/l/c/oee", oee("2026-12-16T10:00:00.000Z", 0.9));
  publisher.publish("pickcell/s/a/l/c/oee", oee("2026-12-16T09:00:00.000Z", 0.8));
  publisher.publish("pickcell/s/a/l/c/oee", R"({"availability": 0.7})");
  publisher.publish("pickcell/s/a/l/c/state", "offline");
  publisher.wait_all();
  ASSERT_TRUE(eventually([&] { return sink.stats().documents >= 2 && sink.stats().bad == 7; }, 10s))
      << sink.metrics_text();
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_cell_documents WHERE kind = 'oee' AND "
                       "(document->>'availability')::float = 0.9"),
            1);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_cell_documents WHERE kind = 'state'"), 1);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_dead_letters WHERE code = 'field'"), 3);
}

TEST_F(PlantSinkTest, UnreachableBrokerIsRetriedUntilItAnswers) {
  const unsigned short port = broker_->port();
  broker_->stop();
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return sink.stats().broker_errors >= 2; }, 10s));
  EXPECT_FALSE(sink.stats().broker_connected);
  EXPECT_TRUE(eventually([&] { return sink.stats().database_connected; }, 10s));
  broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "broker2", port);
  ASSERT_TRUE(eventually([&] { return sink.stats().broker_connected; }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  for (long id = 1; id <= 5; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.wait_all();
  EXPECT_TRUE(eventually([&] { return rows() == 5; }, 10s));
}

TEST_F(PlantSinkTest, BrokerKilledAndRestartedIsReconnected) {
  plant::PlantSink sink(options());
  ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s));
  const unsigned short port = broker_->port();
  broker_->kill_now();
  ASSERT_TRUE(eventually([&] { return !sink.stats().broker_connected; }, 15s));
  broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "broker2", port);
  ASSERT_TRUE(eventually([&] { return sink.stats().broker_connected; }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  for (long id = 1; id <= 5; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.wait_all();
  EXPECT_TRUE(eventually([&] { return rows() == 5; }, 10s));
}

TEST_F(PlantSinkTest, UnreachableDatabaseIsRetriedAndWhatCameMeanwhileIsStored) {
  plant::SinkOptions o = options();
  o.postgres = postgres_->conninfo(database_ + "_later");  // not there yet
  plant::PlantSink sink(o);
  ASSERT_TRUE(eventually([&] { return sink.stats().db_errors >= 2; }, 10s));
  EXPECT_FALSE(sink.stats().database_connected);
  ASSERT_TRUE(eventually([&] { return sink.stats().broker_connected; }, 10s));
  test::TrialPublisher publisher(broker_->uri());
  for (long id = 1; id <= 30; ++id) publisher.publish_trial("s/a/l/c", id);
  publisher.wait_all();
  {
    pqxx::connection admin(postgres_->conninfo());
    pqxx::nontransaction(admin).exec("CREATE DATABASE " + database_ + "_later");
  }
  ASSERT_TRUE(eventually([&] { return sink.stats().inserted == 30; }, 10s)) << sink.metrics_text();
  EXPECT_TRUE(sink.stats().database_connected);
}

// --mqtt ssl:// with --mqtt-ca against a TLS listener (certificates made by
// the openssl CLI); a CA that did not sign the broker's is named in words.
TEST_F(PlantSinkTest, ASinkOverTlsStoresRecordsAndAWrongCaIsNamed) {
  const auto tls = test::make_test_certificates(dir_ / "tls");
  test::BrokerSettings settings;
  settings.tls = tls;
  broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "tls-broker", settings);
  plant::SinkOptions o = options();
  o.mqtt_uri = broker_->tls_uri();
  o.mqtt_ca_file = tls.ca;
  plant::validate_sink_options(o);
  {
    plant::PlantSink sink(o);
    ASSERT_TRUE(eventually([&] { return connected(sink); }, 10s)) << sink.stats().broker_error;
    test::TrialPublisher publisher(broker_->uri());
    for (long id = 1; id <= 6; ++id) publisher.publish_trial("s/a/l/tls", id);
    publisher.wait_all();
    EXPECT_TRUE(eventually([&] { return rows() == 6; }, 10s)) << rows();
  }
  o.mqtt_ca_file = test::make_test_certificates(dir_ / "other-ca").ca;
  o.client_id = "sink-wrong-ca";
  plant::PlantSink wrong(o);
  ASSERT_TRUE(eventually([&] { return wrong.stats().broker_errors >= 2; }, 10s));
  EXPECT_FALSE(wrong.stats().broker_connected);
  EXPECT_EQ(wrong.stats().broker_error,
            "failed the TLS handshake: its certificate is not trusted (not signed by the CA of "
            "--mqtt-ca, or not issued for this host)");
}

// Each scheme pointed at the other's listener is named as that, not as a
// broker that is down (the plain listener closes on a TLS hello without a
// TLS alert, so OpenSSL has nothing to say).
TEST_F(PlantSinkTest, ASchemeAtTheOtherListenerIsNamedNotUnreachable) {
  const auto tls = test::make_test_certificates(dir_ / "tls");
  test::BrokerSettings settings;
  settings.tls = tls;
  broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "tls-broker", settings);
  const plant::SinkOptions base = options();
  const auto error_of = [&](std::string uri, const std::string& client_id) {
    plant::SinkOptions o = base;
    o.mqtt_uri = std::move(uri);
    if (o.mqtt_uri.rfind("ssl://", 0) == 0) o.mqtt_ca_file = tls.ca;
    o.client_id = client_id;
    plant::validate_sink_options(o);
    plant::PlantSink sink(o);
    EXPECT_TRUE(eventually([&] { return sink.stats().broker_errors >= 1; }, 10s));
    EXPECT_FALSE(sink.stats().broker_connected);
    return sink.stats().broker_error;
  };
  const std::string plain = broker_->uri();  // tcp://127.0.0.1:port
  const std::string secure = broker_->tls_uri();
  const std::string ssl_at_plain = error_of("ssl://" + plain.substr(6), "sink-ssl-at-plain");
  EXPECT_EQ(ssl_at_plain.rfind("failed the TLS handshake: ", 0), 0u) << ssl_at_plain;
  EXPECT_NE(ssl_at_plain.find("(is it a plain MQTT listener? use tcp:// for it)"),
            std::string::npos)
      << ssl_at_plain;
  EXPECT_EQ(error_of("tcp://" + secure.substr(6), "sink-tcp-at-tls"),
            "gave no MQTT answer: the port accepts connections but did not answer the MQTT "
            "connect (is it a TLS listener? use ssl:// for it)");
  broker_.reset();
  EXPECT_EQ(error_of(plain, "sink-nobody"), "unreachable (no broker answers there)");
}

// A broker that takes the connection (CONNACK) and then never answers the
// subscription: named as that, not as a port that speaks another protocol.
TEST_F(PlantSinkTest, ASubscriptionWithoutAnAnswerIsNamedAfterTheConnect) {
  namespace asio = boost::asio;
  using asio::ip::tcp;
  asio::io_context io;
  tcp::acceptor acceptor(io, {asio::ip::make_address("127.0.0.1"), 0});
  // Each connection: its CONNECT read, a bare MQTT 5 CONNACK (accepted, no
  // properties), and from then on whatever comes is read and left unanswered.
  struct Peer {
    tcp::socket socket;
    std::array<char, 4096> buffer{};
  };
  std::vector<std::shared_ptr<Peer>> peers;
  std::function<void()> accept_next;
  const std::array<unsigned char, 5> connack{0x20, 0x03, 0x00, 0x00, 0x00};
  std::function<void(std::shared_ptr<Peer>)> read_on = [&](std::shared_ptr<Peer> peer) {
    peer->socket.async_read_some(asio::buffer(peer->buffer),
                                 [&, peer](boost::system::error_code ec, std::size_t) {
                                   if (!ec) read_on(peer);
                                 });
  };
  accept_next = [&] {
    acceptor.async_accept([&](boost::system::error_code ec, tcp::socket socket) {
      if (ec) return;
      auto peer = std::make_shared<Peer>(Peer{std::move(socket)});
      peers.push_back(peer);
      peer->socket.async_read_some(asio::buffer(peer->buffer),
                                   [&, peer](boost::system::error_code read_ec, std::size_t) {
                                     if (read_ec) return;
                                     asio::write(peer->socket, asio::buffer(connack), read_ec);
                                     read_on(peer);
                                   });
      accept_next();
    });
  };
  accept_next();
  std::thread serving([&] { io.run(); });
  {
    plant::SinkOptions o = options();
    o.mqtt_uri = "tcp://127.0.0.1:" + std::to_string(acceptor.local_endpoint().port());
    o.client_id = "sink-no-suback";
    plant::validate_sink_options(o);
    plant::PlantSink sink(o);
    EXPECT_TRUE(eventually([&] { return sink.stats().broker_errors >= 1; }, 10s));
    EXPECT_FALSE(sink.stats().broker_connected);
    EXPECT_EQ(sink.stats().broker_error, "connected, but no SUBACK");
  }
  io.stop();
  serving.join();
}

}  // namespace
}  // namespace pickcell
