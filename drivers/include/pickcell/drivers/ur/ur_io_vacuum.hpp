#pragma once
// The VacuumSystem port on a UR arm's own I/O (`"vacuum": {"kind": "ur-io"}`):
// each cup's valve and blow-off on the controller's digital outputs, written
// through the arm's RTDE input recipe with their masks, and each cup's vacuum
// sensor on an analog input, read from the arm's RTDE stream and scaled by
// `volts_to_pa`. It shares the arm's RTDE link, so the sample rate is the
// RTDE rate.

#include <array>
#include <string>
#include <vector>

#include "pickcell/core/ports/vacuum_system.hpp"

namespace pickcell::drivers::ur {

class UrRobotArm;

/// The settings of a ur-io vacuum, one entry per cup in each list.
struct UrIoVacuumConfig {
  std::vector<int> valves;    ///< digital outputs 0..7 standard, 8..15 configurable
  std::vector<int> blow_off;  ///< digital outputs, as valves
  /// "standard_analog_input0", "standard_analog_input1" or "tool_analog_input0".
  std::vector<std::string> sensors;
  /// vacuum_pa = volts_to_pa[0] * volts + volts_to_pa[1] (Pa below atmosphere).
  std::array<double, 2> volts_to_pa{-20000.0, 0.0};
  double blow_off_s = 0.1;
};

/// Throws InvalidInput naming the field (JSON pointer below the device) of the
/// first bad setting.
void validate(const UrIoVacuumConfig& config);

class UrIoVacuum final : public VacuumSystem {
 public:
  /// `arm` must outlive this vacuum; its RTDE link carries the I/O.
  UrIoVacuum(UrIoVacuumConfig config, UrRobotArm& arm, std::string name = "vacuum");
  ~UrIoVacuum() override;

  std::size_t cup_count() const override;
  PortStatus set_valve(std::size_t cup, bool on) override;
  PortStatus blow_off(std::size_t cup) override;
  PortStatus drain_samples(std::vector<VacuumSample>& out) override;
  double sample_rate_hz() const override;
  void set_live_tap(BoundedQueue<VacuumSample>* tap) override;

 protected:
  void on_configure() override;
  void on_activate() override;
  void on_deactivate() override;

 private:
  UrIoVacuumConfig config_;
  UrRobotArm& arm_;
  BoundedQueue<VacuumSample>* tap_ = nullptr;
};

}  // namespace pickcell::drivers::ur
