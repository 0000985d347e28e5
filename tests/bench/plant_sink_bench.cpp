// The plant sink end to end: K simulated cells publish M synthetic trial
// records into a real Mosquitto (one MQTT client each, QoS 1, as the cells'
// publishers will), S sinks in one share group store them into a real
// PostgreSQL 15, and this prints trials/s from the first publish to the last
// commit, the publish-to-commit latency (p50/p99/max) and what was lost or
// stored twice. The broker alone (a bare subscriber, no database) is the
// reference, measured in the same process.
//
//   plant_sink_bench [--cells 50] [--trials 20000] [--sinks 2] [--batch 200]
//                    [--rate 0 (as fast as they can; or trials/s over all cells)]
//                    [--fast-db (fsync off)] [--spool-sync normal|full]

#include <mqtt/async_client.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <pqxx/pqxx>
#include <string>
#include <thread>
#include <vector>

#include "../plant/mosquitto_broker.hpp"
#include "../plant/postgres_server.hpp"
#include "../plant/trial_publisher.hpp"
#include "bench_flags.hpp"
#include "pickcell/server/plant_sink/plant_sink.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Args {
  int cells = 50;
  long trials = 20000;
  int sinks = 2;
  int batch = 200;
  double rate = 0;  ///< trials/s over all cells; 0: as fast as they can
  bool fast_db = false;
  std::string spool_sync = "normal";  ///< the sinks' spool: normal or full (an fsync per record)
};

std::string cell_path(int k) {
  return "bench/area/line" + std::to_string(k / 10) + "/cell" + std::to_string(k);
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank ? rank - 1 : 0)];
}

// Publishes every cell's share of the records: one client and thread per cell.
double publish_all(const Args& a, const std::string& uri,
                   std::vector<std::vector<std::atomic<std::int64_t>>>& sent_ns) {
  const long per_cell = a.trials / a.cells;
  std::vector<std::string> payloads(static_cast<std::size_t>(per_cell));
  for (long id = 1; id <= per_cell; ++id)
    payloads[static_cast<std::size_t>(id - 1)] = pickcell::test::trial_record(id).dump();
  const auto t0 = Clock::now();
  std::vector<std::thread> cells;
  for (int k = 0; k < a.cells; ++k)
    cells.emplace_back([&, k] {
      pickcell::test::TrialPublisher publisher(uri, "bench-cell-" + std::to_string(k));
      const auto start = Clock::now();
      for (long id = 1; id <= per_cell; ++id) {
        if (a.rate > 0)
          std::this_thread::sleep_until(
              start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                          static_cast<double>(id - 1) * a.cells / a.rate)));
        sent_ns[static_cast<std::size_t>(k)][static_cast<std::size_t>(id)] = now_ns();
        publisher.publish(pickcell::test::trial_topic(cell_path(k), id),
                          payloads[static_cast<std::size_t>(id - 1)]);
      }
      publisher.wait_all();
    });
  for (auto& t : cells) t.join();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{
      "MQTT into PostgreSQL: K cells publish, S sinks store; trials/s, lost, duplicated, p99"};
  app.add_option("--cells", a.cells, "publishing cells")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--trials", a.trials, "records in all")
      ->check(CLI::Range(1L, 100000000L))
      ->capture_default_str();
  pickcell::bench::add_sink_flags(app, a.sinks, a.batch, a.fast_db);
  app.add_option("--rate", a.rate, "trials/s over all cells; 0: as fast as they can")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--spool-sync", a.spool_sync, "the sinks' spool durability")
      ->check(CLI::IsMember({"normal", "full"}))
      ->capture_default_str();
  if (const auto exit_code = pickcell::bench::parse_flags(app, argc, argv)) return *exit_code;
  a.trials = a.trials / a.cells * a.cells;
  const long per_cell = a.trials / a.cells;
  const fs::path dir =
      fs::temp_directory_path() / ("pickcell-plant-bench-" + std::to_string(getpid()));
  fs::remove_all(dir);
  // Declared before the engines, so destroyed after them: the folder goes last.
  struct RemoveAtExit {
    fs::path path;
    ~RemoveAtExit() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } remove_at_exit{dir};
  spdlog::set_level(spdlog::level::warn);
  pickcell::test::PostgresServer postgres(dir / "pg", /*durable=*/!a.fast_db);
  pickcell::test::MosquittoBroker broker(dir / "broker");
  std::printf(
      "plant_sink_bench: %d cells x %ld trials = %ld records, %d sink(s), batch %d, spool %s, "
      "%s, PostgreSQL %s\n",
      a.cells, per_cell, a.trials, a.sinks, a.batch, a.spool_sync.c_str(),
      a.rate > 0 ? ("paced at " + std::to_string(static_cast<long>(a.rate)) + " trials/s").c_str()
                 : "cells as fast as they can",
      a.fast_db ? "fsync off" : "durable (fsync, synchronous_commit on)");

  std::vector<std::vector<std::atomic<std::int64_t>>> sent_ns(static_cast<std::size_t>(a.cells));
  for (auto& c : sent_ns)
    c = std::vector<std::atomic<std::int64_t>>(static_cast<std::size_t>(per_cell + 1));

  // Reference: the broker alone, to a bare subscriber in a share group.
  double broker_rate = 0;
  {
    mqtt::async_client sub(broker.uri(), "bench-reference", mqtt::create_options(MQTTVERSION_5));
    std::atomic<long> got{0};
    sub.set_message_callback([&](mqtt::const_message_ptr) { ++got; });
    sub.connect(mqtt::connect_options_builder().mqtt_version(MQTTVERSION_5).finalize())->wait();
    sub.subscribe("$share/ref/pickcell/+/+/+/+/trial/#", 1)->wait();
    const auto t0 = Clock::now();
    Args ref = a;
    ref.rate = 0;
    publish_all(ref, broker.uri(), sent_ns);
    while (got < a.trials && Clock::now() - t0 < 300s) std::this_thread::sleep_for(1ms);
    broker_rate =
        static_cast<double>(got) / std::chrono::duration<double>(Clock::now() - t0).count();
    sub.unsubscribe("$share/ref/pickcell/+/+/+/+/trial/#")->wait();
    sub.disconnect()->wait();
  }

  std::mutex mutex;
  std::vector<double> latency_s;
  latency_s.reserve(static_cast<std::size_t>(a.trials));
  std::atomic<long> committed{0};
  std::atomic<std::int64_t> last_commit_ns{0};
  auto hook = [&](const std::vector<const pickcell::plant::TrialRow*>& rows) {
    const std::int64_t t = now_ns();
    std::lock_guard lock(mutex);
    for (const auto* r : rows) {
      const int k = std::stoi(r->cell.cell.substr(4));
      latency_s.push_back(
          static_cast<double>(
              t - sent_ns[static_cast<std::size_t>(k)][static_cast<std::size_t>(r->trial_id)]) *
          1e-9);
    }
    committed += static_cast<long>(rows.size());
    last_commit_ns = t;
  };
  std::vector<std::unique_ptr<pickcell::plant::PlantSink>> sinks;
  for (int s = 0; s < a.sinks; ++s) {
    pickcell::plant::SinkOptions o;
    o.mqtt_uri = broker.uri();
    o.postgres = postgres.conninfo();
    o.client_id = "bench-sink-" + std::to_string(s);
    o.metrics_port = -1;
    o.batch = a.batch;
    o.queue = std::max(2000, 4 * a.batch);
    o.spool_sync = *pickcell::plant::spool_sync_from(a.spool_sync);
    pickcell::plant::validate_sink_options(o);
    sinks.push_back(std::make_unique<pickcell::plant::PlantSink>(o, hook));
  }
  const auto ready_by = Clock::now() + 20s;
  while (Clock::now() < ready_by && !std::all_of(sinks.begin(), sinks.end(), [](const auto& s) {
           return s->stats().broker_connected && s->stats().database_connected;
         }))
    std::this_thread::sleep_for(5ms);

  const std::int64_t start_ns = now_ns();
  const double publish_s = publish_all(a, broker.uri(), sent_ns);
  const auto give_up = Clock::now() + 300s;
  while (committed < a.trials && Clock::now() < give_up) std::this_thread::sleep_for(1ms);
  const double total_s = static_cast<double>(last_commit_ns - start_ns) * 1e-9;
  for (auto& s : sinks) s->stop();

  pqxx::connection c(postgres.conninfo());
  pqxx::nontransaction w(c);
  const long rows = w.exec1("SELECT count(*) FROM plant_trials")[0].as<long>();
  const long distinct =
      w.exec1("SELECT count(DISTINCT (cell, trial_id)) FROM plant_trials")[0].as<long>();
  long share[8] = {};
  for (int s = 0; s < a.sinks && s < 8; ++s)
    share[s] = sinks[static_cast<std::size_t>(s)]->stats().inserted;
  std::printf("reference, the broker alone: %.0f records/s\n", broker_rate);
  std::printf("published in %.2f s (%.0f records/s offered)\n", publish_s,
              static_cast<double>(a.trials) / publish_s);
  std::printf("end to end: %.0f trials/s (%ld committed in %.2f s), %.2f of the broker alone\n",
              static_cast<double>(committed) / total_s, committed.load(), total_s,
              static_cast<double>(committed) / total_s / broker_rate);
  std::printf("publish to row committed: p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
              1e3 * quantile(latency_s, 0.5), 1e3 * quantile(latency_s, 0.99),
              1e3 * quantile(latency_s, 1.0));
  std::printf("rows %ld (distinct %ld) of %ld published: lost %ld, duplicated %ld; per sink:", rows,
              distinct, a.trials, a.trials - distinct, rows - distinct);
  for (int s = 0; s < a.sinks && s < 8; ++s) std::printf(" %ld", share[s]);
  std::printf("\n");
  const bool ok = rows == a.trials && distinct == a.trials;
  return ok ? 0 : 1;
}
