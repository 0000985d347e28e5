#pragma once
// Port: the vacuum system, one valve and one vacuum sensor per cup.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell {

/// One reading of one cup's vacuum sensor.
struct VacuumSample {
  double t_s = 0.0;  ///< cell time
  std::uint8_t cup = 0;
  float vacuum_pa = 0.0f;  ///< below atmosphere, positive
};

/// Valves, blow-off and the per-cup vacuum sensor stream.
class VacuumSystem : public Component {
 public:
  using Component::Component;

  virtual std::size_t cup_count() const = 0;
  /// Opens or closes the vacuum valve of a cup.
  virtual PortStatus set_valve(std::size_t cup, bool on) = 0;
  /// A short positive-pressure pulse that releases the part.
  virtual PortStatus blow_off(std::size_t cup) = 0;
  /// Moves every sample taken since the last call into `out` (appending).
  virtual PortStatus drain_samples(std::vector<VacuumSample>& out) = 0;
  /// The sensor rate (Hz).
  virtual double sample_rate_hz() const = 0;
  /// Also copies every sample into `tap` as it is taken (null: none). This is
  /// the live gauges' feed, apart from the cycle's drain_samples(); the driver
  /// pushes without waiting, and a full tap drops its oldest samples.
  virtual void set_live_tap(BoundedQueue<VacuumSample>* tap) = 0;
};

}  // namespace pickcell
