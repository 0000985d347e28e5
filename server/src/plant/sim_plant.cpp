#include "pickcell/server/plant/sim_plant.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/text_input.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/plant/plant_config.hpp"
#include "pickcell/server/recipe_file.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

constexpr int kMaxCells = 500;

/// The `mqtt` section a cell of the plant would have in its config.
json mqtt_section(const SimPlantOptions& o, const std::string& cell) {
  json mqtt = {{"uri", o.mqtt_uri},
               {"path", o.path_prefix + "/" + cell},
               {"outbox_max_rows", o.outbox_max_rows},
               {"reconnect_max_s", o.reconnect_max_s}};
  if (!o.ca_file.empty()) mqtt["ca_file"] = o.ca_file.string();
  return mqtt;
}

std::string cell_name(int k, int cells) {
  char name[32];
  std::snprintf(name, sizeof name, "cell-%0*d", cells >= 100 ? 3 : 2, k + 1);
  return name;
}

}  // namespace

void validate_sim_plant_options(const SimPlantOptions& o) {
  if (o.cells < 1 || o.cells > kMaxCells)
    throw InvalidInput("--cells must be 1 to " + std::to_string(kMaxCells), "cells");
  if (o.trials_per_cell && (*o.trials_per_cell < 1 || *o.trials_per_cell > 100000000))
    throw InvalidInput("--trials-per-cell must be 1 to 100000000", "trials_per_cell");
  if (o.cycle_trials < 1 || o.cycle_trials > 100000)
    throw InvalidInput("--cycle-trials must be 1 to 100000", "cycle_trials");
  if (o.dir.empty()) throw InvalidInput("--dir is required", "dir");
  // The cell's own config check says what is wrong with the broker, the
  // path or the CA; its pointers become the flags here.
  try {
    mqtt_config(mqtt_section(o, cell_name(o.cells - 1, o.cells)));
  } catch (const InvalidInput& e) {
    const std::string& field = e.field();
    if (field == "/mqtt/uri") {
      throw InvalidInput("--mqtt \"" + printable(o.mqtt_uri, 128) +
                             "\" is not a broker URI; expected tcp://host:port or ssl://host:port",
                         "mqtt");
    }
    if (field == "/mqtt/path") {
      throw InvalidInput("--path-prefix \"" + printable(o.path_prefix, 128) +
                             "\" must be site/area/line, each 1 to 64 letters, digits, - or _",
                         "path_prefix");
    }
    if (field == "/mqtt/ca_file")
      throw InvalidInput("--ca-file needs an ssl:// broker URI", "ca_file");
    if (field == "/mqtt/outbox_max_rows")
      throw InvalidInput("--outbox-max-rows must be 1 to 100000000", "outbox_max_rows");
    throw InvalidInput(std::string("--mqtt: ") + e.what(), "mqtt");
  }
  if (!o.ca_file.empty() && !std::ifstream(o.ca_file))
    throw InvalidInput("--ca-file " + printable(o.ca_file.string(), 256) + " cannot be read",
                       "ca_file");
}

struct SimPlant::Cell {
  std::string name;  ///< cell-NN
  std::filesystem::path db;
  db::StoredRecipe recipe;
  std::unique_ptr<CellRuntime> runtime;
  std::unique_ptr<MqttPublisher> publisher;
  long cycles_trials = 0;  ///< trials asked of the cycles started so far
  long stored_before = 0;  ///< counters().trials when this run began
};

SimPlant::SimPlant(SimPlantOptions options) : options_(std::move(options)) {
  validate_sim_plant_options(options_);
  std::filesystem::create_directories(options_.dir);
  // The food recipes are not built-ins (food_recipes.hpp): found by name, as `pickcell sim` does.
  const auto food = food::food_recipe(options_.recipe);
  const Recipe recipe = food ? *food : load_recipe(options_.recipe);
  for (int k = 0; k < options_.cells; ++k) {
    auto cell = std::make_unique<Cell>();
    cell->name = cell_name(k, options_.cells);
    cell->db = options_.dir / (cell->name + ".db");
    {
      // The recipe is the cell's own, as the server seeds it.
      db::TrialStore store(cell->db);
      if (!store.recipe_by_name(recipe.name)) store.save_recipe(recipe);
      cell->recipe = *store.recipe_by_name(recipe.name);
    }
    const MqttConfig mqtt = mqtt_config(mqtt_section(options_, cell->name));
    CellRuntimeOptions runtime;
    runtime.db = cell->db;
    runtime.speed = options_.speed;
    runtime.seed = options_.seed + static_cast<std::uint64_t>(k);
    runtime.tool = recipe.tool;
    runtime.station = recipe.station;
    runtime.outbox_max_rows = mqtt.outbox_max_rows;
    // Nobody watches the live queues here: small ones keep the memory down.
    runtime.live_samples = 256;
    runtime.live_chambers = 256;
    runtime.events = 64;
    // Nor the food cells' camera pictures: rendered five times a second by
    // each of 50 cells, they took most of the CPU the sims and the transport
    // share, and even a first frame a cell (about 20 ms of CPU each) cost the
    // plant's busiest second 1 s of CPU. The trials do not depend on them
    // (the sim measures from the outlines); only the threshold bounds a
    // frame's finder adds are left out.
    runtime.food_frame_period_s = std::numeric_limits<double>::infinity();
    cell->runtime = std::make_unique<CellRuntime>(runtime);
    cell->stored_before = cell->runtime->counters().trials;
    CellRuntime& rt = *cell->runtime;
    cell->publisher = std::make_unique<MqttPublisher>(
        mqtt, "", cell->db, std::vector<plant::Shift>{}, [&rt] { return rt.pack_tags(); });
    cells_.push_back(std::move(cell));
  }
}

SimPlant::~SimPlant() { stop(0.5, 0.0); }

std::string SimPlant::cell_path(int k) const {
  return options_.path_prefix + "/" + cell_name(k, options_.cells);
}

void SimPlant::start() {
  if (started_) return;
  started_ = true;
  for (auto& cell : cells_) cell->publisher->start();
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.connect_wait_s);
  while (std::chrono::steady_clock::now() < deadline &&
         !std::all_of(cells_.begin(), cells_.end(),
                      [](const auto& c) { return c->publisher->status().connected; }))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  step();
}

void SimPlant::start_cycle(Cell& cell) {
  long trials = options_.cycle_trials;
  if (options_.trials_per_cell) {
    const long stored = cell.runtime->counters().trials - cell.stored_before;
    trials = std::min<long>(trials, *options_.trials_per_cell - stored);
    if (trials <= 0) return;
  }
  try {
    cell.runtime->start_cycle(cell.recipe.id, cell.recipe.version, cell.recipe.recipe,
                              static_cast<int>(trials));
    cell.cycles_trials += trials;
  } catch (const StateError& e) {
    // The devices are still coming up: the next step tries again.
    spdlog::debug("sim-plant {}: {}", cell.name, e.what());
  }
}

bool SimPlant::step() {
  if (!started_ || stopped_) return false;
  bool done = true;
  for (auto& cell : cells_) {
    CellRuntime& rt = *cell->runtime;
    rt.poll();
    const long stored = rt.counters().trials - cell->stored_before;
    const bool more = !options_.trials_per_cell || stored < *options_.trials_per_cell;
    if (more) done = false;
    switch (rt.state()) {
      case PackmlState::kIdle:
      case PackmlState::kComplete:
        if (more) start_cycle(*cell);
        break;
      case PackmlState::kStopped:
      case PackmlState::kAborted:
        // A cycle the sim ended (an empty box): refill and go on.
        try {
          rt.command(PackmlCommand::kReset);
        } catch (const StateError& e) {
          spdlog::debug("sim-plant {}: {}", cell->name, e.what());
        }
        break;
      default:
        break;
    }
  }
  return done;
}

void SimPlant::stop(double grace_s, double drain_s) {
  if (stopped_) return;
  stopped_ = true;
  for (auto& cell : cells_) cell->runtime->shutdown(grace_s);
  // Each publisher drains for up to drain_s; they drain side by side.
  if (started_) {
    // A pass of each publisher's loop sees the last trials first.
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(drain_s);
    while (std::chrono::steady_clock::now() < deadline && outbox_pending() > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& cell : cells_) cell->publisher->stop(0.0);
}

std::vector<SimCellStatus> SimPlant::status() const {
  std::vector<SimCellStatus> out;
  for (const auto& cell : cells_) {
    out.push_back({options_.path_prefix + "/" + cell->name, cell->runtime->state(),
                   cell->runtime->counters().trials - cell->stored_before,
                   cell->publisher->status()});
  }
  return out;
}

long SimPlant::trials_stored() const {
  long n = 0;
  for (const auto& cell : cells_) n += cell->runtime->counters().trials - cell->stored_before;
  return n;
}

long SimPlant::outbox_pending() const {
  long n = 0;
  // As the publishers last counted (after each pass over the outbox, and at
  // each failed connection): opening 50 stores to count would cost more.
  for (const auto& cell : cells_) n += cell->publisher->status().pending;
  return n;
}

std::vector<std::filesystem::path> SimPlant::stores() const {
  std::vector<std::filesystem::path> out;
  for (const auto& cell : cells_) out.push_back(cell->db);
  return out;
}

}  // namespace pickcell::server
