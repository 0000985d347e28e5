#pragma once
// The VacuumSystem port on a UR arm's own I/O (`"vacuum": {"kind": "ur-io"}`):
// each cup's valve and blow-off on the controller's digital outputs, written
// through the arm's RTDE input recipe with their masks (so no other output
// changes), and each cup's vacuum sensor on an analog input, read from the
// arm's RTDE stream and scaled by `volts_to_pa`. It shares the arm's RTDE
// link: it is a second consumer of every data package, so the sample rate is
// the RTDE rate, and a sample's time is its package's arrival on the arm's
// cell clock (UrRobotArm::cell_time_s), the same clock as the payload's.
//
// configure() needs the arm's link (configure the arm first); the cyclic calls
// need the arm streaming (active). A blow-off is a pulse: blow_off() writes
// valve off and blow-off on and returns; a timer thread of the vacuum's own
// ends the pulse after blow_off_s. A lost RTDE link puts the vacuum in Error
// with the reason; the outputs then stay as the controller holds them, so a
// plant sets the controller to reset them when the program stops (PolyScope's
// I/O setup: the outputs' "action on program stop").

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pickcell/core/ports/vacuum_system.hpp"
#include "pickcell/drivers/ur/rtde_client.hpp"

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
  double blow_off_s = 0.1;  ///< [0.01, 5]
};

/// Throws InvalidInput naming the field (JSON pointer below the device) of the
/// first bad setting: 1 to 3 cups, the three lists as long as each other, each
/// output 0..15 and used once (valves and blow-off together), each sensor a
/// known analog input used once, a finite non-zero scale, blow_off_s in range.
void validate(const UrIoVacuumConfig& config);

/// The analog inputs a sensor may name.
const std::vector<std::string>& ur_analog_input_names();
/// The voltage of analog input `sensor` in `state` (a name validate() accepts).
double analog_input_volts(const UrState& state, const std::string& sensor);
/// Each cup's vacuum in `state`, scaled by volts_to_pa.
std::vector<float> cup_vacuum_pa(const UrIoVacuumConfig& config, const UrState& state);
/// The masked write that sets each (output, on) pair and nothing else.
UrDigitalOutputs masked_outputs(const std::vector<std::pair<int, bool>>& outputs);

class UrIoVacuum final : public VacuumSystem {
 public:
  /// `arm` must outlive this vacuum; its RTDE link carries the I/O. Throws
  /// InvalidInput (validate()).
  UrIoVacuum(UrIoVacuumConfig config, UrRobotArm& arm, std::string name = "vacuum");
  ~UrIoVacuum() override;

  std::size_t cup_count() const override;
  PortStatus set_valve(std::size_t cup, bool on) override;
  PortStatus blow_off(std::size_t cup) override;
  PortStatus drain_samples(std::vector<VacuumSample>& out) override;
  double sample_rate_hz() const override;
  void set_live_tap(BoundedQueue<VacuumSample>* tap) override;

  /// RTDE packages this vacuum lost because drain_samples() was not called in
  /// time (each is one sample per cup).
  std::uint64_t packages_dropped() const;

 protected:
  void on_configure() override;
  void on_activate() override;
  void on_deactivate() override;

 private:
  class Pulses;
  /// kOk, or kFault after failing the component when the link is gone.
  PortStatus check_link();
  PortStatus write(const std::vector<std::pair<int, bool>>& outputs);
  void all_off();
  UrIoVacuumConfig config_;
  UrRobotArm& arm_;
  std::atomic<BoundedQueue<VacuumSample>*> tap_{nullptr};
  std::atomic<bool> streaming_{false};  // the live tap's gate, read on the RTDE reader thread
  bool has_consumer_ = false;
  RtdeClient::ConsumerId consumer_ = RtdeClient::kDefaultConsumer;
  std::unique_ptr<Pulses> pulses_;
};

}  // namespace pickcell::drivers::ur
