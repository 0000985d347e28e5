// The plant end to end from real cells' outboxes: `pickcell sim-plant`'s
// cells (server/plant/sim_plant.hpp: each the server's CellRuntime with its
// own SQLite store, outbox and MqttPublisher) into one real Mosquitto, S
// sinks in one share group into one real PostgreSQL 15. Three phases, each
// under its own area of the topic tree, each counted in PostgreSQL (lost,
// stored twice):
//   live    the cells run their trials with everything up: trials/s from the
//           first trial to the last commit, and the latency from a trial
//           stored (its ended_utc, written in the trial's own transaction) to
//           its row committed, p50/p99/max;
//   drain   the cells fill their outboxes with the broker down, then the
//           broker comes: the transport's own rate, without the sim;
//   outage  the cells run on while the broker is down for --outage-s (a
//           clean stop, or SIGKILL with --kill) and restarted: the backlog
//           and the time from the restart until all of it is committed.
//
//   plant_sim_bench [--cells 50] [--live 40] [--backlog 40] [--outage-s 60]
//                   [--sinks 2] [--batch 200] [--fast-db] [--kill] [--persistent-broker]
//                   [--live-speed 0 (max; or a multiple of real time, for the live phase)]
//                   [--outage-speed 1 (real time; the cells run on through the outage)]
//                   [--recipe belly-flat (or a food cell's: burger-belt-one)]
//                   [--phases live,drain,outage]
//                   [--cells-dir /dev/shm (the cells' stores on a tmpfs)]

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <pqxx/pqxx>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../plant/mosquitto_broker.hpp"
#include "../plant/postgres_server.hpp"
#include "bench_flags.hpp"
#include "pickcell/core/plant/utc_instant.hpp"
#include "pickcell/server/plant/sim_plant.hpp"
#include "pickcell/server/plant_sink/plant_sink.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using pickcell::server::SimPlant;
using pickcell::server::SimPlantOptions;

struct Args {
  int cells = 50;
  long live = 40;
  long backlog = 40;
  double outage_s = 60;
  int sinks = 2;
  int batch = 200;
  bool fast_db = false;
  bool kill = false;
  bool persistent_broker = false;
  double live_speed = 0;    ///< the live phase's sim speed; 0: max
  double outage_speed = 1;  ///< the outage phase's: real time, as a plant's cells run
  std::string recipe = "belly-flat";
  std::string phases = "live,drain,outage";  ///< which to run
  /// Where the cells' stores go; empty: beside the engines'. Fifty cells on
  /// one machine share its disk's fsyncs, where a plant's have a disk each:
  /// a tmpfs here (/dev/shm) stands in for those.
  std::string cells_dir;
  bool runs(const std::string& phase) const { return phases.find(phase) != std::string::npos; }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank ? rank - 1 : 0)];
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::int64_t utc_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// What the sinks committed, per phase (the topic's area) and cell: the
/// trial ids seen, the latencies and the last commit.
class Commits {
 public:
  void on_commit(const std::vector<const pickcell::plant::TrialRow*>& rows) {
    const std::int64_t now_ms = utc_now_ms();
    std::lock_guard lock(mutex_);
    for (const auto* r : rows) {
      Phase& p = phases_[r->cell.area];
      const std::string& cell = r->cell.cell;  // cell-NN
      const auto k = static_cast<std::size_t>(std::stoi(cell.substr(cell.find('-') + 1)) - 1);
      if (p.seen.size() <= k) p.seen.resize(k + 1);
      auto& seen = p.seen[k];
      const auto id = static_cast<std::size_t>(r->trial_id);
      if (seen.size() <= id) seen.resize(id + 1024, 0);
      if (!seen[id]) {
        seen[id] = 1;
        ++p.count;
      }
      if (r->ended_utc)
        if (const auto stored = pickcell::plant::parse_utc(*r->ended_utc))
          p.latency_s.push_back(static_cast<double>(now_ms - *stored) * 1e-3);
      p.last_commit = Clock::now();
    }
  }
  long count(const std::string& phase) {
    std::lock_guard lock(mutex_);
    return phases_[phase].count;
  }
  Clock::time_point last_commit(const std::string& phase) {
    std::lock_guard lock(mutex_);
    return phases_[phase].last_commit;
  }
  std::vector<double> latency_s(const std::string& phase) {
    std::lock_guard lock(mutex_);
    return phases_[phase].latency_s;
  }
  /// The first (cell index, trial id) of 1..stored[k] not committed, or (-1, 0).
  std::pair<long, long> first_missing(const std::string& phase, const std::vector<long>& stored) {
    std::lock_guard lock(mutex_);
    const Phase& p = phases_[phase];
    for (std::size_t k = 0; k < stored.size(); ++k)
      for (long id = 1; id <= stored[k]; ++id)
        if (k >= p.seen.size() || p.seen[k].size() <= static_cast<std::size_t>(id) ||
            !p.seen[k][static_cast<std::size_t>(id)])
          return {static_cast<long>(k), id};
    return {-1, 0};
  }
  /// Whether every cell k has its trials 1..stored[k] committed.
  bool has_all(const std::string& phase, const std::vector<long>& stored) {
    std::lock_guard lock(mutex_);
    const Phase& p = phases_[phase];
    for (std::size_t k = 0; k < stored.size(); ++k) {
      if (stored[k] == 0) continue;
      if (k >= p.seen.size()) return false;
      const auto& seen = p.seen[k];
      if (seen.size() <= static_cast<std::size_t>(stored[k])) return false;
      for (long id = 1; id <= stored[k]; ++id)
        if (!seen[static_cast<std::size_t>(id)]) return false;
    }
    return true;
  }

 private:
  struct Phase {
    std::vector<std::vector<char>> seen;  ///< [cell][trial id]
    long count = 0;
    std::vector<double> latency_s;
    Clock::time_point last_commit{};
  };
  std::mutex mutex_;
  std::map<std::string, Phase> phases_;
};

/// All of a phase's `stored` trials committed, or the cells' outboxes empty
/// and nothing committed for 5 s (what is missing then is lost).
bool settled(Commits& commits, const std::string& phase, long stored, const SimPlant& plant) {
  if (commits.count(phase) >= stored) return true;
  return plant.outbox_pending() == 0 && commits.count(phase) > 0 &&
         Clock::now() - commits.last_commit(phase) > 5s;
}

bool wait_until(const std::function<bool()>& done, std::chrono::seconds timeout,
                const std::function<void()>& meanwhile = {}) {
  const auto end = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > end) return false;
    if (meanwhile) meanwhile();
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

/// Rows and distinct (cell, trial_id) of a phase in PostgreSQL; prints the
/// lost and duplicated counts against `stored`; true when both are 0.
bool check_rows(const std::string& conninfo, const std::string& phase, long stored) {
  pqxx::connection c(conninfo);
  pqxx::nontransaction w(c);
  const auto r = w.exec_params1(
      "SELECT count(*), count(DISTINCT (cell, trial_id)) FROM plant_trials WHERE area = $1", phase);
  const long rows = r[0].as<long>(), distinct = r[1].as<long>();
  std::printf(
      "  %s in PostgreSQL: %ld rows, %ld distinct of %ld stored: lost %ld, duplicated %ld\n",
      phase.c_str(), rows, distinct, stored, stored - distinct, rows - distinct);
  return rows == stored && distinct == stored;
}

/// Where the cells' publishers spent their time (summed over the cells).
void print_publishers(const SimPlant& plant) {
  double read_s = 0, send_s = 0, mark_s = 0;
  long sent = 0, marks = 0;
  for (const auto& c : plant.status()) {
    read_s += c.mqtt.read_s;
    send_s += c.mqtt.send_s;
    mark_s += c.mqtt.mark_s;
    sent += c.mqtt.trials_sent;
    marks += c.mqtt.marks;
  }
  const double n = std::max(1L, sent);
  std::printf(
      "  publishers: %ld trials sent; per trial %.3f ms CPU reading its record and making the "
      "JSON, %.3f ms CPU handing it on; %ld mark transactions (%.1f trials, %.2f ms each)\n",
      sent, 1e3 * read_s / n, 1e3 * send_s / n, marks, sent / std::max(1.0, double(marks)),
      1e3 * mark_s / std::max(1.0, double(marks)));
}

/// CPU seconds used so far by this process's threads, by thread name (the
/// cells' pickcell-cycle, pickcell-writer and pickcell-mqtt, the sinks'
/// sink-writer, paho's MQTTAsync_rcv), and by the machine's postgres and
/// mosquitto processes: the difference over a phase is where its CPU went.
std::map<std::string, double> cpu_by_thread() {
  std::map<std::string, double> out;
  const double ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
  const auto add = [&](const fs::path& stat_file) {
    std::ifstream in(stat_file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close + 2 > text.size()) return;
    std::istringstream fields(text.substr(close + 2));
    std::string skipped;
    for (int k = 0; k < 11; ++k) fields >> skipped;  // state .. cmajflt (fields 3 to 13)
    double user_ticks = 0, system_ticks = 0;
    if (!(fields >> user_ticks >> system_ticks)) return;
    out[text.substr(open + 1, close - open - 1)] += (user_ticks + system_ticks) / ticks_per_s;
  };
  std::error_code ec;
  for (const auto& task : fs::directory_iterator("/proc/self/task", ec)) add(task.path() / "stat");
  for (const auto& process : fs::directory_iterator("/proc", ec)) {
    std::ifstream comm_file(process.path() / "comm");
    std::string comm;
    if (std::getline(comm_file, comm) && (comm == "postgres" || comm == "mosquitto"))
      add(process.path() / "stat");
  }
  return out;
}

/// The CPU a phase's `trials` took, by thread name, in ms per trial.
void print_cpu(const std::map<std::string, double>& before,
               const std::map<std::string, double>& after, long trials) {
  std::vector<std::pair<double, std::string>> used;
  double total = 0;
  for (const auto& [name, s] : after) {
    const auto was = before.find(name);
    const double d = s - (was == before.end() ? 0.0 : was->second);
    if (d <= 0) continue;
    used.emplace_back(d, name);
    total += d;
  }
  std::sort(used.rbegin(), used.rend());
  const double n = std::max(1L, trials);
  std::printf("  CPU: %.3f ms per trial in all:", 1e3 * total / n);
  for (const auto& [s, name] : used)
    if (s >= 0.01 * total) std::printf(" %s %.3f,", name.c_str(), 1e3 * s / n);
  std::printf("\n");
}

SimPlantOptions cells_options(const Args& a, const std::string& uri, const fs::path& dir,
                              const std::string& phase) {
  SimPlantOptions o;
  o.cells = a.cells;
  o.mqtt_uri = uri;
  o.dir = (a.cells_dir.empty() ? dir : fs::path(a.cells_dir) / dir.filename()) / phase;
  o.path_prefix = "bench/" + phase + "/line";
  o.recipe = a.recipe;
  o.reconnect_max_s = 0.5;  // back within half a second of the broker
  o.outbox_max_rows = 10000000;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each line as it comes, into a pipe too
  Args a;
  CLI::App app{"sim-plant's cells -> Mosquitto -> sinks -> PostgreSQL: live, drain, outage"};
  app.add_option("--cells", a.cells, "simulated cells")
      ->check(CLI::Range(1, 500))
      ->capture_default_str();
  app.add_option("--live", a.live, "trials per cell, live phase")
      ->check(CLI::Range(1L, 1000000L))
      ->capture_default_str();
  app.add_option("--backlog", a.backlog, "trials per cell, drain phase")
      ->check(CLI::Range(1L, 1000000L))
      ->capture_default_str();
  app.add_option("--outage-s", a.outage_s, "broker down this long in the outage phase")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  pickcell::bench::add_sink_flags(app, a.sinks, a.batch, a.fast_db);
  app.add_flag("--kill", a.kill, "SIGKILL the broker for the outage, not SIGTERM");
  app.add_flag("--persistent-broker", a.persistent_broker,
               "the broker keeps its sessions across the restart");
  app.add_option("--live-speed", a.live_speed, "the live phase's sim speed; 0: max")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--outage-speed", a.outage_speed, "the outage phase's sim speed; 0: max")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--recipe", a.recipe, "the cells' recipe")->capture_default_str();
  app.add_option("--phases", a.phases, "which phases to run, comma-separated")
      ->capture_default_str();
  app.add_option("--cells-dir", a.cells_dir,
                 "the cells' stores here (a tmpfs: a disk of their own each); default: beside "
                 "the engines")
      ->check(CLI::ExistingDirectory);
  if (const auto exit_code = pickcell::bench::parse_flags(app, argc, argv)) return *exit_code;
  const fs::path dir =
      fs::temp_directory_path() / ("pickcell-plant-sim-bench-" + std::to_string(getpid()));
  fs::remove_all(dir);
  // Declared before the engines, so destroyed after them: the folder goes last.
  struct RemoveAtExit {
    fs::path path;
    ~RemoveAtExit() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } remove_at_exit{dir},
      remove_cells_at_exit{a.cells_dir.empty() ? dir : fs::path(a.cells_dir) / dir.filename()};
  spdlog::set_level(spdlog::level::err);
  pickcell::test::PostgresServer postgres(dir / "pg", /*durable=*/!a.fast_db);
  // Not persistent by default: a restarted broker has no sessions, the
  // sinks subscribe again, and what the cells sent before that is refused
  // ("no matching subscribers") and sent again from their outboxes.
  // --persistent-broker keeps the sessions across the restart instead.
  pickcell::test::BrokerSettings broker_settings;
  broker_settings.persistent = a.persistent_broker;
  pickcell::test::MosquittoBroker broker(dir / "broker", broker_settings);
  std::printf(
      "plant_sim_bench: %d sim cells (%s, speed max, stores in %s) -> Mosquitto -> %d sink(s), "
      "batch %d -> PostgreSQL %s\n",
      a.cells, a.recipe.c_str(), a.cells_dir.empty() ? "the engines' folder" : a.cells_dir.c_str(),
      a.sinks, a.batch, a.fast_db ? "fsync off" : "durable (fsync, synchronous_commit on)");

  Commits commits;
  std::vector<std::unique_ptr<pickcell::plant::PlantSink>> sinks;
  for (int s = 0; s < a.sinks; ++s) {
    pickcell::plant::SinkOptions o;
    o.mqtt_uri = broker.uri();
    o.postgres = postgres.conninfo();
    o.client_id = "bench-sink-" + std::to_string(s);
    o.metrics_port = -1;
    o.batch = a.batch;
    o.queue = std::max(2000, 4 * a.batch);
    o.backoff_max = 500ms;  // back within half a second of the broker, as the cells
    pickcell::plant::validate_sink_options(o);
    sinks.push_back(std::make_unique<pickcell::plant::PlantSink>(
        o, [&commits](const auto& rows) { commits.on_commit(rows); }));
  }
  if (!wait_until(
          [&] {
            return std::all_of(sinks.begin(), sinks.end(), [](const auto& s) {
              return s->stats().broker_connected && s->stats().database_connected;
            });
          },
          30s)) {
    std::fprintf(stderr, "the sinks did not connect\n");
    return 1;
  }
  bool ok = true;

  // 1. Live: everything up, the cells as fast as they go.
  if (a.runs("live")) {
    SimPlantOptions o = cells_options(a, broker.uri(), dir, "live");
    o.trials_per_cell = a.live;
    o.speed = a.live_speed;
    o.cycle_trials = static_cast<int>(std::min(a.live, 1000L));
    SimPlant plant(o);
    // From the start, as the time: the 50 stores' creation is not a trial's.
    const auto cpu_before = cpu_by_thread();
    const auto t0 = Clock::now();
    plant.start();
    wait_until([&] { return plant.step(); }, 3600s);
    const double sim_s = seconds_since(t0);
    const long stored = plant.trials_stored();
    const bool all = wait_until([&] { return settled(commits, "live", stored, plant); }, 300s);
    const double e2e_s = std::chrono::duration<double>(commits.last_commit("live") - t0).count();
    const auto cpu_after = cpu_by_thread();  // the cells' threads end with stop()
    plant.stop(1.0, 10.0);
    const auto latency = commits.latency_s("live");
    std::printf(
        "live: %ld trials stored by %d cells at speed %s in %.2f s (the sim: %.0f trials/s)\n",
        stored, a.cells, a.live_speed > 0 ? std::to_string(a.live_speed).c_str() : "max", sim_s,
        stored / sim_s);
    std::printf("  end to end: %.0f trials/s (%ld committed %.2f s after the start)%s\n",
                commits.count("live") / e2e_s, commits.count("live"), e2e_s,
                all ? "" : " -- NOT ALL ARRIVED");
    std::printf("  trial stored to row committed: p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
                1e3 * quantile(latency, 0.5), 1e3 * quantile(latency, 0.99),
                1e3 * quantile(latency, 1.0));
    print_publishers(plant);
    print_cpu(cpu_before, cpu_after, stored);
    ok = check_rows(postgres.conninfo(), "live", stored) && all && ok;
  }

  // 2. Drain: the outboxes filled with the broker down, then the broker.
  if (a.runs("drain")) {
    SimPlantOptions o = cells_options(a, broker.uri(), dir, "drain");
    o.trials_per_cell = a.backlog;
    o.cycle_trials = static_cast<int>(std::min(a.backlog, 1000L));
    o.connect_wait_s = 0;  // there is no broker to wait for
    broker.stop();
    SimPlant plant(o);
    const auto t0 = Clock::now();
    plant.start();
    wait_until([&] { return plant.step(); }, 3600s);
    const double fill_s = seconds_since(t0);
    const long stored = plant.trials_stored();
    const auto up = Clock::now();
    broker.start();
    const bool all = wait_until([&] { return settled(commits, "drain", stored, plant); }, 600s);
    const double drain_s = std::chrono::duration<double>(commits.last_commit("drain") - up).count();
    plant.stop(1.0, 10.0);
    std::printf("drain: %ld trials in %d outboxes (filled in %.1f s with the broker down)\n",
                stored, a.cells, fill_s);
    std::printf("  broker up to the last row committed: %.2f s, %.0f trials/s%s\n", drain_s,
                stored / drain_s, all ? "" : " -- NOT ALL ARRIVED");
    print_publishers(plant);
    ok = check_rows(postgres.conninfo(), "drain", stored) && all && ok;
  }

  // 3. Outage: the broker down mid-run for outage_s, the cells running on.
  if (a.runs("outage")) {
    SimPlantOptions o = cells_options(a, broker.uri(), dir, "outage");
    o.speed = a.outage_speed;
    SimPlant plant(o);  // no trial limit: they run until stopped
    plant.start();
    const auto step = [&] { plant.step(); };
    wait_until([&] { return plant.trials_stored() >= a.cells; }, 600s, step);
    const long before = plant.trials_stored();
    if (a.kill)
      broker.kill_now();
    else
      broker.stop();
    const auto down = Clock::now();
    wait_until([&] { return seconds_since(down) >= a.outage_s; }, 3600s, step);
    std::vector<long> stored_at_restart;
    for (const auto& c : plant.status()) stored_at_restart.push_back(c.trials);
    long backlog_stored = 0;
    for (long n : stored_at_restart) backlog_stored += n;
    const long backlog = backlog_stored - commits.count("outage");
    const auto up = Clock::now();
    broker.start();
    auto report_at = Clock::now() + 10s;
    // A trial that stays missing for 15 s while later ones arrive is lost:
    // the drain is over without it (the count in PostgreSQL says so).
    std::pair<long, long> stuck{-1, 0};
    auto missing_since = Clock::now();
    const bool drained = wait_until(
        [&] {
          if (commits.has_all("outage", stored_at_restart)) return true;
          const auto now_missing = commits.first_missing("outage", stored_at_restart);
          if (now_missing != stuck) {
            stuck = now_missing;
            missing_since = Clock::now();
          }
          return Clock::now() - missing_since > 15s && plant.outbox_pending() < 2L * a.cells;
        },
        900s,
        [&] {
          step();
          if (Clock::now() < report_at) return;
          report_at += 10s;
          int connected = 0;
          for (const auto& c : plant.status()) connected += c.mqtt.connected ? 1 : 0;
          const auto missing = commits.first_missing("outage", stored_at_restart);
          long bad = 0;
          for (const auto& s : sinks) bad += s->stats().bad;
          std::printf(
              "  ... %.0f s after the restart: %ld committed, %ld in "
              "the outboxes, %d cells connected; waiting for cell %ld "
              "trial %ld; %ld bad\n",
              seconds_since(up), commits.count("outage"), plant.outbox_pending(), connected,
              missing.first + 1, missing.second, bad);
        });
    const bool complete = commits.has_all("outage", stored_at_restart);
    const double drain_s = seconds_since(up) - (complete ? 0.0 : 15.0);
    const long live_during_drain = plant.trials_stored() - backlog_stored;
    plant.stop(1.0, 60.0);
    const long stored = plant.trials_stored();
    const bool all = wait_until([&] { return commits.count("outage") >= stored; }, 120s);
    std::printf(
        "outage: cells at speed %s, the broker %s for %.0f s after %ld trials; %ld trials "
        "stored meanwhile\n",
        a.outage_speed > 0 ? std::to_string(a.outage_speed).c_str() : "max",
        a.kill ? "killed (SIGKILL)" : "stopped (SIGTERM)", a.outage_s, before,
        backlog_stored - before);
    std::printf(
        "  backlog at the restart %ld trials: all committed %.2f s after the restart (%.0f "
        "trials/s, with %ld new trials from the running cells)%s\n",
        backlog, drain_s, backlog / drain_s, live_during_drain,
        complete ? "" : " -- SOME NEVER CAME");
    ok = check_rows(postgres.conninfo(), "outage", stored) && all && drained && complete && ok;
  }
  for (auto& s : sinks) s->stop();
  return ok ? 0 : 1;
}
