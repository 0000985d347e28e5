// Placeholder so that the device factory links while the ur-io vacuum is
// written (issue 13 §3): configure() refuses, every cyclic call is kNotActive.
#include "pickcell/drivers/ur/ur_io_vacuum.hpp"

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/ur/ur_robot_arm.hpp"

namespace pickcell::drivers::ur {

void validate(const UrIoVacuumConfig&) {}

UrIoVacuum::UrIoVacuum(UrIoVacuumConfig config, UrRobotArm& arm, std::string name)
    : VacuumSystem(std::move(name)), config_(std::move(config)), arm_(arm) {}
UrIoVacuum::~UrIoVacuum() = default;
std::size_t UrIoVacuum::cup_count() const { return config_.valves.size(); }
PortStatus UrIoVacuum::set_valve(std::size_t, bool) { return PortStatus::kNotActive; }
PortStatus UrIoVacuum::blow_off(std::size_t) { return PortStatus::kNotActive; }
PortStatus UrIoVacuum::drain_samples(std::vector<VacuumSample>&) { return PortStatus::kNotActive; }
double UrIoVacuum::sample_rate_hz() const { return arm_.rtde().connected() ? 500.0 : 0.0; }
void UrIoVacuum::set_live_tap(BoundedQueue<VacuumSample>* tap) { tap_ = tap; }
void UrIoVacuum::on_configure() { throw IoError("the ur-io vacuum is not built yet"); }
void UrIoVacuum::on_activate() {}
void UrIoVacuum::on_deactivate() {}

}  // namespace pickcell::drivers::ur
