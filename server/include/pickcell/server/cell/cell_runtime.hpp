#pragma once
// The running cell: its devices, the pick cycle on its own thread
// (CycleWorker), the PackML state and alarms (PackmlController), the trial
// writer and the live queues. The server's handlers call it from any thread;
// nothing they do waits on the cycle, and the cycle never waits on them: its
// signals leave through bounded queues.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "pickcell/core/cell_kind.hpp"
#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/cycle/packml_state.hpp"
#include "pickcell/core/pcb/smart_cup_trial.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "pickcell/server/cell/cell_status.hpp"
#include "pickcell/server/cell/cell_view.hpp"
#include "pickcell/server/cell/cycle_worker.hpp"
#include "pickcell/server/cell/latency_summary.hpp"
#include "pickcell/server/cell/packml_controller.hpp"
#include "pickcell/server/cell/stream_event.hpp"

namespace pickcell::drivers {
struct DeviceSettings;
}

namespace pickcell::server {

class FoodLiveView;  // food_trial_source.hpp

struct CellRuntimeOptions {
  std::filesystem::path db;
  double speed = 1.0;  ///< sim time per wall time; 0 = as fast as possible
  std::uint64_t seed = 1;
  std::size_t live_samples = 8192;  ///< vacuum samples awaiting the stream (5 s at 500 Hz × 3)
  std::size_t events = 1024;        ///< events awaiting the stream
  /// Chamber samples awaiting the stream (a PCB cell): 10 s at 100 Hz, and more.
  std::size_t live_chambers = 4096;
  /// The one cell this runtime runs; recipes of another tool or station are refused.
  Tool tool = Tool::kPistonCups;
  StationKind station = StationKind::kMeatBox;
  /// The config's `drivers`: which devices are real (null: every one the
  /// sim's). Any real device runs the cell at speed 1; the PCB cell runs on
  /// the sim's only, for now (a real one is refused: InvalidInput).
  std::shared_ptr<const drivers::DeviceSettings> devices;
  /// Unsent MQTT outbox rows the store may hold (0: no broker, no outbox);
  /// past it the `mqtt_outbox_full` alarm is raised.
  std::int64_t outbox_max_rows = 0;
  /// A food cell's least wall time between two rendered camera frames (the
  /// console's live picture; a frame costs tens of ms); none: the source's
  /// own (FoodTrialSource::kFramePeriod_s). Infinity: none, for cells
  /// nobody watches.
  std::optional<double> food_frame_period_s;
};

class CellRuntime {
 public:
  explicit CellRuntime(CellRuntimeOptions options);
  ~CellRuntime();
  CellRuntime(const CellRuntime&) = delete;
  CellRuntime& operator=(const CellRuntime&) = delete;

  /// The recipe the next cycle runs when none is named. Throws StateError while
  /// a cycle runs, or when the recipe is for another tool or station.
  void select_recipe(std::int64_t recipe_id, int version, const Recipe& recipe);
  /// Starts a cycle of `trials` trials; returns its id once the database has
  /// it. Throws StateError (409) unless Idle or Complete, when the recipe is
  /// for another tool or station, or while a device is not active (in Error,
  /// say) or the robot is in a safety stop.
  std::int64_t start_cycle(std::int64_t recipe_id, int version, const Recipe& recipe, int trials);
  /// hold, resume, stop, abort or reset; throws StateError if not allowed now
  /// (a reset while the robot still reports a safety stop, say).
  void command(PackmlCommand command);
  /// Settles Holding into Held once the cycle is between trials (called by the
  /// stream pump's timer).
  void poll();
  /// Ends the running cycle safely: a controlled stop (a piece in the gripper
  /// is placed first), an abort after `grace_s`, then the database is flushed.
  void shutdown(double grace_s);

  PackmlState state() const;
  bool recipe_running(std::int64_t recipe_id) const;
  /// What GET /cell shows (server/api/cell_snapshot.hpp makes the document).
  CellView view() const;
  /// The running or last cycle's live progress, if it is this one.
  std::optional<nlohmann::json> cycle_progress(std::int64_t cycle_id) const;
  CellCounters counters() const;
  /// The PackML PackTags now (issue 14).
  plant::PackTags pack_tags() const;
  CellHealth health() const;
  /// Each trial's planning time (wall clock, the plan's timing.total_ms), for /metrics.
  LatencySummary::Snapshot plan_latency() const { return plan_latency_.snapshot(); }

  CellKind kind() const { return cell_kind_of(options_.tool); }

  /// Every vacuum sample as the sensors take it, for the live gauges.
  BoundedQueue<VacuumSample>& live_samples() { return live_samples_; }
  /// Every chamber sample of a PCB cell's smart cup, for the live traces.
  BoundedQueue<pcb::ChamberSample>& live_chambers() { return live_chambers_; }
  /// When the latest few trials began (cell time), oldest first: what the
  /// stream needs to say which trial a live sample belongs to. (A batch drained
  /// after a trial ended may hold the end of one trial and the start of the next.)
  std::vector<TrialStart> recent_trial_starts() const;
  /// Phase events, state changes, alarms and stored trial results, for the stream.
  BoundedQueue<StreamEvent>& events() { return events_; }
  /// A food cell's latest frame and rate for the console; null for other kinds.
  std::shared_ptr<const FoodLiveView> food_live() const { return food_live_; }

 private:
  /// Throws StateError unless the recipe is for this cell's tool and station.
  void check_fits(const Recipe& recipe) const;
  void on_written(const db::WrittenTrial& trial);

  CellRuntimeOptions options_;
  bool simulated_ = true;  ///< every device is the sim's
  BoundedQueue<VacuumSample> live_samples_;
  BoundedQueue<StreamEvent> events_;
  BoundedQueue<pcb::ChamberSample> live_chambers_;
  db::TrialWriter writer_;
  PackmlController packml_;  ///< its lock guards what follows
  std::optional<SelectedRecipe> recipe_;
  CellProgress progress_;
  std::optional<std::chrono::steady_clock::time_point> last_poll_;
  std::int64_t outbox_refused_ = 0;  ///< as last seen by poll()
  LatencySummary plan_latency_;
  std::shared_ptr<FoodLiveView> food_live_;  ///< a food cell's; shared with its source
  std::unique_ptr<CycleWorker> worker_;      ///< last: its thread uses all the above
};

}  // namespace pickcell::server
