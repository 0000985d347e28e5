#include "pickcell/server/cell/meat_trial_source.hpp"

#include <string>

#include "pickcell/core/meat/planner.hpp"

namespace pickcell::server {

using json = nlohmann::json;

MeatTrialSource::MeatTrialSource(std::unique_ptr<DeviceFactory> devices,
                                 BoundedQueue<VacuumSample>& live)
    : devices_(std::move(devices)) {
  devices_->set_live_tap(&live);
}

void MeatTrialSource::warm_up() { warm_up_planners(); }

void MeatTrialSource::prepare(const Recipe& recipe) {
  runner_.reset();  // it refers to the cycle, which may be rebuilt
  if (devices_->prepare(recipe, renew_.exchange(false)) || !cycle_) {
    cycle_.reset();  // it refers to the old ports
    cycle_.emplace(devices_->ports(), CycleSettings{}, edge_model_);
  }
}

void MeatTrialSource::arm() {
  // The CycleRunner clears what an earlier cycle asked the PickCycle for.
  runner_.reset();
  runner_.emplace(*cycle_, devices_->ports().clock);
}

CycleSummary MeatTrialSource::run(const Recipe& recipe, int trials, std::uint64_t first_index,
                                  CycleObserver& observer) {
  return runner_->run(recipe, trials, first_index, &observer);
}

namespace {

std::string robot_state_word(RobotState state) {
  switch (state) {
    case RobotState::kIdle:
      return "idle";
    case RobotState::kMoving:
      return "moving";
    case RobotState::kProtectiveStop:
      return "protective_stop";
    case RobotState::kFault:
      return "fault";
  }
  return "fault";
}

}  // namespace

json MeatTrialSource::drivers() const {
  json drivers = json::array();
  for (const CellDevice& device : devices_->devices()) {
    const ComponentStatus status = device.component->status();
    json entry = {{"device", device.role},
                  {"name", status.name},
                  {"driver", device.driver},
                  {"state", std::string(to_string(status.state))},
                  {"message", status.message}};
    if (device.robot) {
      entry["robot_state"] = robot_state_word(device.robot->robot_state());
      if (std::string stop = device.robot->safety_stop(); !stop.empty())
        entry["safety_stop"] = std::move(stop);
    }
    drivers.push_back(std::move(entry));
  }
  return drivers;
}

}  // namespace pickcell::server
