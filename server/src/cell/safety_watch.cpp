#include "pickcell/server/cell/safety_watch.hpp"

namespace pickcell::server {

SafetyAlarm safety_alarm(const std::string& words) {
  const auto has = [&](const char* w) { return words.find(w) != std::string::npos; };
  if (has("emergency")) {
    return {
        "emergency_stop",
        "the robot is in an emergency stop: make the cell safe, release the emergency stop "
        "button, then power the arm on and release the brakes at the teach pendant; then reset"};
  }
  if (has("safeguard")) {
    return {"safeguard_stop",
            "the robot is in a safeguard stop: close the guard or leave the protected zone (the "
            "safeguard input), resume at the teach pendant if it asks; then reset"};
  }
  if (has("protective")) {
    return {"protective_stop",
            "the robot is in a protective stop: find and remove its cause, then unlock the "
            "protective stop at the teach pendant; then reset"};
  }
  return {"safety_stop",
          "the robot is in " + words + ": clear it at the teach pendant; then reset"};
}

std::optional<SafetyAlarm> SafetyWatch::observe(const std::string& words) {
  if (words == current_) return std::nullopt;
  current_ = words;
  if (words.empty()) return std::nullopt;
  return safety_alarm(words);
}

}  // namespace pickcell::server
