#pragma once
// Keeps simulated time in step with wall time (real time, or N times faster),
// or lets it run as fast as the CPU allows.

#include <chrono>

namespace pickcell::sim {

/// Sleeps so that cell time advances at `speed` times wall time; speed 0 runs
/// as fast as possible.
class SimPacer {
 public:
  explicit SimPacer(double speed = 1.0) : speed_(speed) {}
  void set_speed(double speed);
  double speed() const { return speed_; }
  /// Called after each simulation tick with the new cell time.
  void pace(double cell_time_s);
  /// Called after `cell_s` of idle cell time (a held cell). Unpaced, the world
  /// would race through it and spin a core; this sleeps it in real time instead.
  void idle(double cell_s);

 private:
  using Clock = std::chrono::steady_clock;
  double speed_;
  bool anchored_ = false;
  Clock::time_point wall_anchor_;
  double cell_anchor_s_ = 0.0;
};

}  // namespace pickcell::sim
