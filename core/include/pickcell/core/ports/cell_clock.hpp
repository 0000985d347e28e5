#pragma once
// Port: cell time. Real hardware reads a monotonic clock; the simulated cell
// advances its world when the cycle waits.

namespace pickcell {

/// The time base the pick cycle runs on.
class CellClock {
 public:
  virtual ~CellClock() = default;
  /// Seconds since the cell started.
  virtual double now_s() const = 0;
  /// Lets `duration_s` of cell time pass.
  virtual void wait_for(double duration_s) = 0;
  /// Lets `duration_s` of cell time pass while the cell waits for an operator
  /// (held between trials). A clock whose wait_for does not sleep, like a
  /// simulation run as fast as it can, must sleep here, so that a held cell
  /// costs no CPU however long the operator takes.
  virtual void idle_for(double duration_s) { wait_for(duration_s); }
};

}  // namespace pickcell
