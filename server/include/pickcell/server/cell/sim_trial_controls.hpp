#pragma once
// The operator's controls of an all-sim trial source (the PCB cell's and the
// food cell's): hold, resume, stop and abort set flags the cycle thread reads
// between trials; a held source lets cell time go on, paced, until resumed.

#include <atomic>
#include <optional>

#include "pickcell/drivers/sim/sim_pacer.hpp"
#include "pickcell/server/cell/trial_source.hpp"

namespace pickcell::server {

class SimTrialControls : public TrialSource {
 public:
  void hold() override { hold_ = true; }
  void resume() override { hold_ = false; }
  void stop() override { stop_ = true; }
  void abort() override { abort_ = true; }
  bool held() const override { return held_; }

 protected:
  /// Clears every control for a new cycle (arm()).
  void reset_controls() {
    hold_ = false;
    held_ = false;
    stop_ = false;
    abort_ = false;
  }
  bool aborting() const { return abort_; }
  /// How the cycle ends here, if the operator stopped or aborted it.
  std::optional<CycleEnd> interrupted() const {
    if (abort_) return CycleEnd::kAborted;
    if (stop_) return CycleEnd::kStopped;
    return std::nullopt;
  }
  /// Between trials: while held, cell time goes on in polls of 50 ms, paced;
  /// then how the cycle ends here, if it was stopped or aborted.
  std::optional<CycleEnd> wait_while_held(sim::SimPacer& pacer, double& cell_time_s) {
    constexpr double kHeldPoll_s = 0.05;
    while (hold_ && !stop_ && !abort_) {
      held_ = true;
      cell_time_s += kHeldPoll_s;
      pacer.pace(cell_time_s);
      pacer.idle(kHeldPoll_s);
    }
    held_ = false;
    return interrupted();
  }
  /// The cycle is over: the source is not held.
  void end_held() { held_ = false; }

 private:
  std::atomic<bool> hold_{false};
  std::atomic<bool> held_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> abort_{false};
};

}  // namespace pickcell::server
