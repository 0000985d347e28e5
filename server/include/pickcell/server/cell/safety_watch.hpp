#pragma once
// The robot's safety stops as alarms: each occurrence of a protective,
// safeguard or emergency stop raises one alarm, in a cycle or not, with its
// code and what the operator must do. The robot's controller owns the stop:
// pickcell never unlocks it, never closes a popup, never powers the arm on.

#include <optional>
#include <string>

namespace pickcell::server {

/// A safety stop as an alarm: its code and message.
struct SafetyAlarm {
  std::string code;     ///< "protective_stop", "safeguard_stop", "emergency_stop", "safety_stop"
  std::string message;  ///< the plain words and what to do at the cell
};

/// The alarm for `words` (a RobotArm::safety_stop(), not empty).
SafetyAlarm safety_alarm(const std::string& words);

class SafetyWatch {
 public:
  /// The robot's safety stop now ("" for none). Returns the alarm to raise
  /// when a stop begins (or turns into another); nothing while it lasts.
  std::optional<SafetyAlarm> observe(const std::string& words);
  /// The stop in force as last observed, or empty.
  const std::string& current() const { return current_; }

 private:
  std::string current_;
};

}  // namespace pickcell::server
