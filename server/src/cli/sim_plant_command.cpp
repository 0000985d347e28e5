// `pickcell sim-plant`: N simulated cells in one process, each with its own
// cell id, store, outbox and MQTT publisher (server/plant/sim_plant.hpp),
// publishing to one broker as a plant's cells would. Prints the trials
// stored and sent every few seconds; with --trials-per-cell it ends once the
// cells have run them and their outboxes are sent (or --drain-s is over).

#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/buffered_stderr_sink.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/plant/sim_plant.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

struct SimPlantFlags {
  server::SimPlantOptions options;
  std::string speed = "max";
  long trials_per_cell = 0;
  double report_s = 5.0;
  double drain_s = 60.0;
};

/// "12 cells: 1200 stored, 1180 sent, 20 in the outboxes, 12 connected"
void report(const server::SimPlant& plant, double elapsed_s) {
  long sent = 0, pending = 0;
  int connected = 0;
  const auto cells = plant.status();
  for (const auto& c : cells) {
    sent += c.mqtt.trials_sent;
    pending += c.mqtt.pending;
    connected += c.mqtt.connected ? 1 : 0;
  }
  const long stored = plant.trials_stored();
  std::printf(
      "sim-plant: %.1f s, %zu cells: %ld trials stored (%.0f/s), %ld sent, %ld in the outboxes, "
      "%d connected\n",
      elapsed_s, cells.size(), stored, elapsed_s > 0 ? stored / elapsed_s : 0.0, sent, pending,
      connected);
  std::fflush(stdout);
}

int run_sim_plant(SimPlantFlags& flags, CLI::App& command) {
  auto logger =
      std::make_shared<spdlog::logger>("pickcell", std::make_shared<server::BufferedStderrSink>());
  logger->flush_on(spdlog::level::warn);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %l %v", spdlog::pattern_time_type::utc);
  spdlog::set_default_logger(logger);
  // Fifty cells' info lines (each connection, each cycle) would drown the report.
  spdlog::set_level(spdlog::level::warn);
  spdlog::cfg::load_env_levels();
  server::SimPlantOptions& o = flags.options;
  std::unique_ptr<server::SimPlant> plant;
  try {
    o.speed = server::parse_speed(flags.speed);
    if (command.count("--trials-per-cell")) o.trials_per_cell = flags.trials_per_cell;
    if (flags.report_s <= 0 || flags.drain_s < 0)
      throw InvalidInput("--report-s must be over 0 and --drain-s at least 0", "report_s");
    server::validate_sim_plant_options(o);
    plant = std::make_unique<server::SimPlant>(o);
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell sim-plant: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::printf("sim-plant: %d cells under pickcell/%s/cell-NN/, stores in %s, broker %s\n", o.cells,
              o.path_prefix.c_str(), o.dir.string().c_str(), o.mqtt_uri.c_str());
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  plant->start();
  auto next_report = t0 + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(flags.report_s));
  bool done = false;
  while (!g_stop && !done) {
    done = plant->step();
    if (Clock::now() >= next_report) {
      report(*plant, elapsed());
      next_report += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(flags.report_s));
    }
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double run_s = elapsed();
  const long stored = plant->trials_stored();
  std::printf("sim-plant: %ld trials stored in %.1f s (%.0f trials/s over %d cells)\n", stored,
              run_s, run_s > 0 ? stored / run_s : 0.0, o.cells);
  // Done (or told to stop): the cells end, the outboxes drain for a while.
  plant->stop(2.0, g_stop ? std::min(flags.drain_s, 5.0) : flags.drain_s);
  report(*plant, elapsed());
  const long pending = plant->outbox_pending();
  if (pending > 0) {
    std::printf("sim-plant: %ld trials are still in the outboxes (sent when a cell runs again)\n",
                pending);
    return g_stop ? 0 : 1;
  }
  return 0;
}

}  // namespace

CommandRunner add_sim_plant_command(CLI::App& app) {
  auto flags = std::make_shared<SimPlantFlags>();
  CLI::App* command = app.add_subcommand(
      "sim-plant", "run N simulated cells in one process, each publishing to the MQTT broker");
  server::SimPlantOptions& o = flags->options;
  o.dir = "sim-plant";
  command->add_option("--cells", o.cells, "number of cells (1 to 500)")->required();
  command->add_option("--mqtt", o.mqtt_uri, "broker URI, tcp://host:port or ssl://host:port")
      ->required();
  command->add_option("--speed", flags->speed, "max, or a multiple of real time")
      ->capture_default_str();
  command->add_option("--trials-per-cell", flags->trials_per_cell,
                      "trials each cell runs, then stop (default: until SIGINT/SIGTERM)");
  command->add_option("--dir", o.dir, "folder for the cells' stores (cell-NN.db)")
      ->capture_default_str();
  command->add_option("--path-prefix", o.path_prefix, "site/area/line of the cells")
      ->capture_default_str();
  command->add_option("--recipe", o.recipe, "built-in recipe name or recipe JSON file")
      ->capture_default_str();
  command->add_option("--seed", o.seed, "cell k runs the sim on seed + k")->capture_default_str();
  command->add_option("--cycle-trials", o.cycle_trials, "trials per cycle")->capture_default_str();
  command->add_option("--ca-file", o.ca_file, "PEM CA the broker's certificate is checked with");
  command->add_option("--outbox-max-rows", o.outbox_max_rows, "unsent trials a cell's outbox holds")
      ->capture_default_str();
  command->add_option("--report-s", flags->report_s, "seconds between progress lines")
      ->capture_default_str();
  command
      ->add_option("--drain-s", flags->drain_s,
                   "after the trials, how long the outboxes may take to drain")
      ->capture_default_str();
  return [flags, command] { return run_sim_plant(*flags, *command); };
}

}  // namespace pickcell::cli
