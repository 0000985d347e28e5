#pragma once
// The cell clock the ports see, forwarding to the clock that keeps cell time
// now: the steady clock, or the current simulated world's (which is rebuilt
// for a new box). A real device that holds a clock (the folder camera) holds
// this one, so it never outlives the clock it reads.

#include <functional>

#include "pickcell/core/ports/cell_clock.hpp"

namespace pickcell::server {

class SwitchedClock final : public CellClock {
 public:
  explicit SwitchedClock(CellClock& target) : target_(&target) {}
  /// On the cycle thread, between cycles.
  void switch_to(CellClock& target) { target_ = &target; }
  /// Called on each idle wait (a held cycle between trials), on the cycle
  /// thread: what the runtime looks after meanwhile (the safety stops).
  void on_idle(std::function<void()> hook) { on_idle_ = std::move(hook); }

  double now_s() const override { return target_->now_s(); }
  void wait_for(double duration_s) override { target_->wait_for(duration_s); }
  void idle_for(double duration_s) override {
    if (on_idle_) on_idle_();
    target_->idle_for(duration_s);
  }

 private:
  CellClock* target_;
  std::function<void()> on_idle_;
};

}  // namespace pickcell::server
