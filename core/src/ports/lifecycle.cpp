#include "pickcell/core/ports/lifecycle.hpp"

#include "pickcell/core/errors.hpp"

namespace pickcell {

std::string_view to_string(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured:
      return "unconfigured";
    case LifecycleState::kInactive:
      return "inactive";
    case LifecycleState::kActive:
      return "active";
    case LifecycleState::kError:
      return "error";
  }
  return "error";
}

std::string_view to_string(PortStatus status) {
  switch (status) {
    case PortStatus::kOk:
      return "ok";
    case PortStatus::kTimeout:
      return "timeout";
    case PortStatus::kNotActive:
      return "not active";
    case PortStatus::kProtectiveStop:
      return "protective stop";
    case PortStatus::kFault:
      return "fault";
    case PortStatus::kStopped:
      return "stopped";
  }
  return "fault";
}

void Component::transition(LifecycleState from, LifecycleState to, std::string_view verb) {
  if (state_ != from) {
    throw StateError(name_ + ": cannot " + std::string(verb) + " from state " +
                     std::string(to_string(state_)));
  }
  state_ = to;
}

void Component::run_hook(void (Component::*hook)()) {
  // A hook that throws leaves the component in Error, with the reason shown.
  try {
    (this->*hook)();
  } catch (const std::exception& e) {
    fail(e.what());
    throw;
  }
}

void Component::configure() {
  transition(LifecycleState::kUnconfigured, LifecycleState::kInactive, "configure");
  run_hook(&Component::on_configure);
}

void Component::activate() {
  transition(LifecycleState::kInactive, LifecycleState::kActive, "activate");
  run_hook(&Component::on_activate);
}

void Component::deactivate() {
  transition(LifecycleState::kActive, LifecycleState::kInactive, "deactivate");
  on_deactivate();
}

void Component::fail(std::string message) {
  state_ = LifecycleState::kError;
  message_ = std::move(message);
}

void Component::recover() {
  transition(LifecycleState::kError, LifecycleState::kUnconfigured, "recover");
  message_.clear();
}

}  // namespace pickcell
