#pragma once
// The simulated PCB station behind core's ports: the smart cup's chamber
// sensors, the belt's encoder and the colour camera, each a Component with the
// ports' lifecycle, reading the one PcbWorld they share.

#include "pickcell/core/ports/chamber_sensor.hpp"
#include "pickcell/core/ports/color_camera.hpp"
#include "pickcell/core/ports/conveyor.hpp"
#include "pickcell/drivers/sim/pcb/pcb_world.hpp"

namespace pickcell::sim::pcb {

/// The four chamber transducers: what the chambers hold now, with noise.
class SimChamberSensor : public ChamberSensor {
 public:
  explicit SimChamberSensor(PcbWorld& world) : ChamberSensor("chamber_sensor"), world_(world) {}
  std::size_t chamber_count() const override { return 4; }
  ChamberReading read() override;
  double sample_rate_hz() const override { return world_.config().sensor_rate_hz; }

 private:
  PcbWorld& world_;
};

/// The belt's encoder and drive speed (zero on a table).
class SimConveyor : public Conveyor {
 public:
  explicit SimConveyor(PcbWorld& world) : Conveyor("conveyor"), world_(world) {}
  ConveyorReading read() override;

 private:
  PcbWorld& world_;
};

/// The top-down camera and the calibration the cell was given.
class SimColorCamera : public ColorCamera {
 public:
  explicit SimColorCamera(PcbWorld& world) : ColorCamera("color_camera"), world_(world) {}
  ColorFrame capture() override;
  PlaneCalibration calibration() const override;
  double frame_rate_hz() const override { return 5.0; }

 private:
  PcbWorld& world_;
};

}  // namespace pickcell::sim::pcb
