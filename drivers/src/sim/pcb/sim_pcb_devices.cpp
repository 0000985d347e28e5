#include "pickcell/drivers/sim/pcb/sim_pcb_devices.hpp"

namespace pickcell::sim::pcb {

ChamberReading SimChamberSensor::read() {
  ChamberReading r;
  r.t_s = world_.now_s();
  if (!active()) {
    r.status = PortStatus::kNotActive;
    return r;
  }
  const std::array<double, 4> p = world_.chamber_vacuum_now();
  r.vacuum_pa.assign(p.begin(), p.end());
  return r;
}

ConveyorReading SimConveyor::read() {
  ConveyorReading r;
  r.t_s = world_.now_s();
  if (!active()) {
    r.status = PortStatus::kNotActive;
    return r;
  }
  r.encoder_count = world_.encoder_count();
  r.speed_m_per_s = world_.config().belt_velocity.norm();
  return r;
}

ColorFrame SimColorCamera::capture() {
  ColorFrame f;
  f.t_s = world_.now_s();
  if (!active()) {
    f.status = PortStatus::kNotActive;
    return f;
  }
  PlaneCalibration unused;
  f.bgr = world_.render(unused);
  return f;
}

PlaneCalibration SimColorCamera::calibration() const { return world_.calibration(); }

}  // namespace pickcell::sim::pcb
