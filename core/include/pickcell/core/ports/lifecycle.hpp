#pragma once
// The lifecycle every hardware port shares (after ros2_control's hardware
// components): one meaning per state, transitions that throw on misuse.
//
//   Unconfigured --configure--> Inactive --activate--> Active
//        ^                        ^   <--deactivate--     |
//        +------- recover ---- Error <------ fail --------+  (fail from any state)

#include <string>
#include <string_view>

namespace pickcell {

/// Where a component is in its lifecycle.
enum class LifecycleState {
  kUnconfigured,  ///< constructed; no connection, no parameters applied
  kInactive,      ///< configured and connected, not commanding anything
  kActive,        ///< accepting cyclic calls
  kError,         ///< failed; needs recover() and configure() again
};

std::string_view to_string(LifecycleState state);

/// What the console shows for one component.
struct ComponentStatus {
  std::string name;
  LifecycleState state = LifecycleState::kUnconfigured;
  std::string message;  ///< the last error, or empty
};

/// The result of a cyclic call. Setup and misuse throw; these do not.
enum class PortStatus {
  kOk,
  kTimeout,         ///< the device did not answer in time
  kNotActive,       ///< the component is not in the Active state
  kProtectiveStop,  ///< the robot's safety system stopped it
  kFault,           ///< the device reported a fault
  kStopped,         ///< a stop() command ended the call early
};

std::string_view to_string(PortStatus status);

/// Base of every port: the lifecycle and its status.
class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  /// Unconfigured → Inactive. Throws StateError from any other state.
  void configure();
  /// Inactive → Active. Throws StateError from any other state.
  void activate();
  /// Active → Inactive. Throws StateError from any other state.
  void deactivate();
  /// Any state → Error, keeping the message for the console.
  void fail(std::string message);
  /// Error → Unconfigured. Throws StateError from any other state.
  void recover();

  LifecycleState state() const { return state_; }
  bool active() const { return state_ == LifecycleState::kActive; }
  ComponentStatus status() const { return {name_, state_, message_}; }
  const std::string& name() const { return name_; }

 protected:
  virtual void on_configure() {}
  virtual void on_activate() {}
  virtual void on_deactivate() {}

 private:
  void transition(LifecycleState from, LifecycleState to, std::string_view verb);
  void run_hook(void (Component::*hook)());

  std::string name_;
  LifecycleState state_ = LifecycleState::kUnconfigured;
  std::string message_;
};

}  // namespace pickcell
