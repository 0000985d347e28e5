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
};

}  // namespace pickcell
