#pragma once
// Port: a conveyor belt with an incremental encoder on a roller.

#include <cstdint>

#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell {

/// One reading of the belt.
struct ConveyorReading {
  PortStatus status = PortStatus::kOk;
  double t_s = 0.0;                ///< cell time of the reading
  std::int64_t encoder_count = 0;  ///< pulses since the conveyor was activated
  double speed_m_per_s = 0.0;      ///< the drive's measured belt speed
};

/// The belt's position and speed. The cell does not drive the belt: it runs
/// open loop (the PCB paper's 94 mm/s) and the cell follows it.
class Conveyor : public Component {
 public:
  using Component::Component;

  virtual ConveyorReading read() = 0;
};

}  // namespace pickcell
