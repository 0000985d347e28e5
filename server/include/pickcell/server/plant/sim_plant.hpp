#pragma once
// A plant of simulated cells in one process (`pickcell sim-plant`, issue 14):
// each cell is the server's own CellRuntime (its sim devices, PackML state,
// trial writer and SQLite store with its MQTT outbox) with its own
// MqttPublisher, under its own cell id `<site>/<area>/<line>/cell-NN`. So
// what reaches the broker is what a real cell sends: the `GET /trials/{id}`
// documents from the store, the state, tags and OEE topics, in order, each
// trial marked sent on its PUBACK. Only the HTTP side of the server is left
// out (50 listeners and I/O pools would cost threads and nothing else).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pickcell/core/cycle/packml_state.hpp"
#include "pickcell/server/plant/mqtt_publisher.hpp"

namespace pickcell::server {

/// What sim-plant runs. `validate_sim_plant_options` checks it all.
struct SimPlantOptions {
  int cells = 0;
  double speed = 0.0;             ///< sim time per wall time; 0: as fast as the machine goes
  std::string mqtt_uri;           ///< tcp://host:port or ssl://host:port
  std::filesystem::path ca_file;  ///< ssl:// only
  /// Trials each cell runs; none: until stop().
  std::optional<long> trials_per_cell;
  std::filesystem::path dir;                  ///< the cells' stores: <dir>/cell-NN.db
  std::string path_prefix = "sim/area/line";  ///< site/area/line
  std::string recipe = "belly-flat";          ///< a built-in recipe or a recipe file
  std::uint64_t seed = 1;                     ///< cell k runs on seed + k
  int cycle_trials = 100;                     ///< trials per cycle (cycles follow each other)
  std::int64_t outbox_max_rows = 100000;
  double reconnect_max_s = 2.0;
  /// How long start() waits for the publishers to connect before the first
  /// cycles (they run without a broker too: the outboxes keep the trials).
  double connect_wait_s = 5.0;
};

/// Throws InvalidInput naming the flag (`--cells`, `--mqtt`, `--path-prefix`,
/// `--ca-file`, ...) for a bad value.
void validate_sim_plant_options(const SimPlantOptions& options);

/// One cell as sim-plant last saw it.
struct SimCellStatus {
  std::string cell;  ///< site/area/line/cell-NN
  PackmlState state = PackmlState::kIdle;
  long trials = 0;  ///< stored by this run
  MqttPublisherStatus mqtt;
};

class SimPlant {
 public:
  /// Creates the folder, the cells' stores (with the recipe) and their
  /// runtimes and publishers; nothing runs before start(). Throws InvalidInput.
  explicit SimPlant(SimPlantOptions options);
  ~SimPlant();
  SimPlant(const SimPlant&) = delete;
  SimPlant& operator=(const SimPlant&) = delete;

  /// Starts the publishers, waits up to connect_wait_s for them to connect,
  /// and starts the cells' first cycles.
  void start();
  /// Keeps the cells going (call every few tens of ms): settles their states,
  /// starts the next cycle of a cell that finished one and has trials left,
  /// resets a cell that stopped. True once every cell has run its trials.
  bool step();
  /// Ends the cycles (a controlled stop, an abort after `grace_s`), then
  /// gives the publishers up to `drain_s` to send what the outboxes hold.
  void stop(double grace_s = 2.0, double drain_s = 2.0);

  std::vector<SimCellStatus> status() const;
  /// Trials stored over all cells by this run.
  long trials_stored() const;
  /// Unsent outbox rows over all cells, as the publishers last counted them.
  long outbox_pending() const;
  /// The cells' store files, in cell order.
  std::vector<std::filesystem::path> stores() const;
  /// site/area/line/cell-NN of cell `k` (0-based).
  std::string cell_path(int k) const;

 private:
  struct Cell;
  void start_cycle(Cell& cell);

  SimPlantOptions options_;
  std::vector<std::unique_ptr<Cell>> cells_;
  bool started_ = false;
  bool stopped_ = false;
};

}  // namespace pickcell::server
