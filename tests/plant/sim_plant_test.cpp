// `pickcell sim-plant` into a real Mosquitto, a sink and a real PostgreSQL 15:
// every cell's trials land once each, as the cell's own GET /trials/{id}
// documents; bad flags exit 2 with the reason.

#include "pickcell/server/plant/sim_plant.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <pqxx/pqxx>
#include <set>

#include "cli_run.hpp"
#include "eventually.hpp"
#include "mosquitto_broker.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/plant_sink/plant_sink.hpp"
#include "postgres_server.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

class SimPlantTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pickcell-sim-plant-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    postgres_ = std::make_unique<test::PostgresServer>(dir_ / "pg");
    broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "broker");
  }
  void TearDown() override {
    broker_.reset();
    postgres_.reset();
    fs::remove_all(dir_);
  }
  std::unique_ptr<plant::PlantSink> sink(const std::string& id) const {
    plant::SinkOptions o;
    o.mqtt_uri = broker_->uri();
    o.postgres = postgres_->conninfo();
    o.client_id = id;
    o.metrics_port = -1;
    o.batch = 20;
    o.backoff_min = 50ms;
    o.backoff_max = 200ms;
    plant::validate_sink_options(o);
    auto s = std::make_unique<plant::PlantSink>(o);
    EXPECT_TRUE(test::eventually(
        [&] { return s->stats().broker_connected && s->stats().database_connected; }, 20s));
    return s;
  }
  long query_long(const std::string& sql) const {
    pqxx::connection c(postgres_->conninfo());
    return pqxx::nontransaction(c).exec1(sql)[0].as<long>();
  }

  fs::path dir_;
  std::unique_ptr<test::PostgresServer> postgres_;
  std::unique_ptr<test::MosquittoBroker> broker_;
};

TEST_F(SimPlantTest, EveryCellsTrialsLandOnceEachAsTheCellsOwnDocuments) {
  const int kCells = 3;
  const long kTrials = 8;
  auto a = sink("sink-a");
  auto b = sink("sink-b");
  server::SimPlantOptions o;
  o.cells = kCells;
  o.mqtt_uri = broker_->uri();
  o.trials_per_cell = kTrials;
  o.cycle_trials = 5;  // two cycles a cell
  o.dir = dir_ / "cells";
  o.path_prefix = "s1/a1/l1";
  o.reconnect_max_s = 0.5;
  server::SimPlant plant(o);
  plant.start();
  ASSERT_TRUE(test::eventually([&] { return plant.step(); }, 120s, 20ms))
      << plant.trials_stored() << " trials stored";
  EXPECT_EQ(plant.trials_stored(), kCells * kTrials);
  ASSERT_TRUE(test::eventually(
      [&] { return query_long("SELECT count(*) FROM plant_trials") >= kCells * kTrials; }, 60s))
      << query_long("SELECT count(*) FROM plant_trials") << " rows";
  plant.stop(1.0, 5.0);
  a->stop();
  b->stop();
  EXPECT_EQ(plant.outbox_pending(), 0);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_trials"), kCells * kTrials);
  EXPECT_EQ(query_long("SELECT count(DISTINCT (cell, trial_id)) FROM plant_trials"),
            kCells * kTrials);
  EXPECT_EQ(a->stats().inserted + b->stats().inserted, kCells * kTrials);

  // Each cell under its own id, with its own trial ids; each row is the
  // cell's stored trial as GET /trials/{id} gives it, without the traces.
  pqxx::connection c(postgres_->conninfo());
  pqxx::nontransaction w(c);
  const auto stores = plant.stores();
  for (int k = 0; k < kCells; ++k) {
    const std::string cell = plant.cell_path(k);
    EXPECT_EQ(cell, "s1/a1/l1/cell-0" + std::to_string(k + 1));
    db::TrialStore store(stores[static_cast<std::size_t>(k)]);
    const auto ids = w.exec_params(
        "SELECT trial_id, record::text FROM plant_trials WHERE cell = $1 "
        "ORDER BY trial_id",
        cell);
    ASSERT_EQ(ids.size(), static_cast<std::size_t>(kTrials)) << cell;
    for (const auto& row : ids) {
      const auto id = row[0].as<std::int64_t>();
      const auto detail = store.trial(id);
      ASSERT_TRUE(detail) << cell << " trial " << id;
      json expected = server::trial_detail_json(*detail, false);
      expected["cell"] = cell;
      expected["trial_id"] = id;
      EXPECT_EQ(json::parse(row[1].as<std::string>()), expected) << cell << " trial " << id;
    }
  }
  // The cells' states and OEE came too.
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_cell_documents WHERE kind = 'state'"), kCells);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_cell_documents WHERE kind = 'oee'"), kCells);
}

TEST_F(SimPlantTest, TheCommandRunsTheCellsAndEndsOnceTheirOutboxesAreSent) {
  auto a = sink("sink-a");
  const auto run =
      test::run_cli("sim-plant --cells 2 --trials-per-cell 4 --mqtt " + broker_->uri() + " --dir " +
                        (dir_ / "cli").string() + " --path-prefix p1/a1/l9 --report-s 0.5",
                    "timeout 120 ");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("8 trials stored in"));
  EXPECT_THAT(run.output, HasSubstr("8 sent, 0 in the outboxes"));
  ASSERT_TRUE(
      test::eventually([&] { return query_long("SELECT count(*) FROM plant_trials") >= 8; }, 20s));
  a->stop();
  EXPECT_EQ(query_long("SELECT count(DISTINCT (cell, trial_id)) FROM plant_trials "
                       "WHERE cell LIKE 'p1/a1/l9/cell-0_'"),
            8);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_trials"), 8);
}

TEST(SimPlantCli, BadFlagsExit2WithTheReason) {
  struct Case {
    std::string args, says;
  };
  const std::vector<Case> cases = {
      {"--mqtt tcp://b:1883", "--cells is required"},
      {"--cells 2", "--mqtt is required"},
      {"--cells 0 --mqtt tcp://b:1883", "--cells must be 1 to 500"},
      {"--cells 501 --mqtt tcp://b:1883", "--cells must be 1 to 500"},
      {"--cells two --mqtt tcp://b:1883", "cells"},
      {"--cells 2 --mqtt http://b:80", "is not a broker URI"},
      {"--cells 2 --mqtt tcp://b:1883 --trials-per-cell 0", "--trials-per-cell must be"},
      {"--cells 2 --mqtt tcp://b:1883 --path-prefix a/b", "--path-prefix \"a/b\" must be"},
      {"--cells 2 --mqtt tcp://b:1883 --path-prefix 'a/b/#'", "--path-prefix"},
      {"--cells 2 --mqtt tcp://b:1883 --speed fast", "speed \"fast\""},
      {"--cells 2 --mqtt tcp://b:1883 --recipe nope", "recipe \"nope\""},
      {"--cells 2 --mqtt tcp://b:1883 --ca-file /etc/hostname", "--ca-file needs an ssl://"},
      {"--cells 2 --mqtt ssl://b:8883 --ca-file /nonexistent.pem", "cannot be read"},
  };
  for (const Case& c : cases) {
    const auto run = test::run_cli("sim-plant --dir /nonexistent/never " + c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.output;
    EXPECT_THAT(run.output, HasSubstr(c.says)) << c.args;
  }
}

}  // namespace
}  // namespace pickcell
