#pragma once
// One device of the cell as the runtime supervises it and GET /cell lists it.

#include <functional>
#include <string>

#include "pickcell/core/ports/robot_arm.hpp"

namespace pickcell::server {

struct CellDevice {
  std::string role;                 ///< "robot", "vacuum", "camera"
  std::string driver;               ///< "sim", "ur", "ur-io", "iolink-modbus", "folder"
  Component* component = nullptr;   ///< whose lifecycle the runtime drives and lists
  const RobotArm* robot = nullptr;  ///< the robot's: its state and safety stop
  /// Why an Active device has stopped working though it has not failed
  /// itself yet (a link lost between cycles), or empty. On the cycle thread.
  std::function<std::string()> fault;
};

}  // namespace pickcell::server
