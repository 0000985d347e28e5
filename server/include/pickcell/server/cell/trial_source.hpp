#pragma once
// How a cell kind makes its trials. CellRuntime keeps the bookkeeping every
// kind shares (the PackML state, the writer, counters, alarms, the cycle's
// progress); a TrialSource sets the devices up for a recipe and runs the
// cycle's trials on them, reporting through a CycleObserver.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "pickcell/core/cycle/cycle_runner.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/server/cell/cell_device.hpp"

namespace pickcell::server {

/// One implementation per cell kind (MeatTrialSource, PcbTrialSource).
///
/// Threads: prepare(), run() and drivers() are called on the cycle thread;
/// arm() and the commands come under the runtime's lock, the commands from any
/// thread and only while run() may be running; they return at once.
class TrialSource {
 public:
  virtual ~TrialSource() = default;

  /// One-time start-up on the cycle thread before the first cycle (the
  /// planners' caches), so that the first trial does not pay for it.
  virtual void warm_up() {}

  /// Sets the devices up for the recipe (the simulated scene it needs).
  virtual void prepare(const Recipe& recipe) = 0;
  /// A new cycle begins: requests given to an earlier one are forgotten, and
  /// the commands below reach this one from now on.
  virtual void arm() = 0;
  /// Runs up to `trials` trials numbered from `first_index`; blocks until the
  /// cycle ends (done, or a command or the cell ended it).
  virtual CycleSummary run(const Recipe& recipe, int trials, std::uint64_t first_index,
                           CycleObserver& observer) = 0;

  /// Pause between trials (PackML Held), and go on.
  virtual void hold() = 0;
  virtual void resume() = 0;
  /// Controlled stop: the running trial ends safely first.
  virtual void stop() = 0;
  /// Stop motion now.
  virtual void abort() = 0;
  /// Whether a hold has taken effect (the cycle waits between trials).
  virtual bool held() const = 0;

  /// The devices and their states, as GET /cell lists them.
  virtual nlohmann::json drivers() const = 0;
  /// The next prepare() starts from fresh devices (a refilled box, a re-homed
  /// robot): after an empty box or a protective stop has been reset.
  virtual void renew() = 0;

  /// The devices whose lifecycle the runtime drives (configure, activate,
  /// recover) between cycles; on the cycle thread. None: the source's own.
  virtual std::vector<CellDevice> devices() const { return {}; }
  /// Called on the cycle thread while a held cycle waits between trials.
  virtual void on_idle(std::function<void()> hook) { (void)hook; }
  /// Every device is the sim's.
  virtual bool simulated() const { return true; }
};

}  // namespace pickcell::server
