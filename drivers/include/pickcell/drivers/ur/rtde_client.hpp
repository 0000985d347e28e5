#pragma once
// An RTDE client for a Universal Robots controller (port 30004, protocol 2).
//
// connect() runs the handshake on the caller's thread: it negotiates protocol
// version 2, reads the controller version, sets up the output recipe (the
// robot's pose, joints, force, modes, safety and I/O bits, analog inputs) at
// the configured rate (and output_int_register_24 and 25, the control
// script's progress), and two input recipes: the command registers the
// control script reads (input_int_register_24.., input_double_register_24..)
// and the digital outputs with their masks. start() asks the controller to
// stream; from then on a thread of the client's own reads the data packages
// and keeps the latest, with its arrival time. Every package goes to each
// consumer's own bounded queue (the arm's payload drain is the default one; the
// ur-io vacuum adds its own), so two consumers each get every package, and a
// consumer that falls behind loses its own oldest ones only. A connection that closes, fails
// or goes quiet longer than `stale_after_s` makes the client lost, with the
// reason; write calls then return a status, they do not throw.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell::drivers::ur {

/// The settings of the RTDE link.
struct RtdeConfig {
  std::string host = "127.0.0.1";
  int port = 30004;
  double frequency_hz = 500.0;  ///< (0, 500] on e-Series, (0, 125] on CB3
  int int_registers = 4;        ///< input_int_register_24.. (0..24)
  int double_registers = 8;     ///< input_double_register_24.. (0..24)
  double connect_timeout_s = 2.0;
  double reply_timeout_s = 1.0;       ///< for each handshake reply
  double stale_after_s = 1.0;         ///< no data package for this long: lost
  std::size_t queue_capacity = 4096;  ///< packages kept for drain() (8 s at 500 Hz)
  /// Resend the last command registers once per received data package, so a
  /// control script's rtde_set_watchdog on them fires when pickcell stops.
  bool feed_watchdog = true;
};

/// Throws InvalidInput naming the field (JSON pointer) of the first bad setting.
void validate(const RtdeConfig& config);

/// The output variables the client asks for, in recipe order.
const std::vector<std::string>& rtde_output_names();

struct UrControllerVersion {
  std::uint32_t major = 0;
  std::uint32_t minor = 0;
  std::uint32_t bugfix = 0;
  std::uint32_t build = 0;
};

/// One data package, decoded. Units as the controller sends them: m and rad
/// (axis-angle) for poses, rad for joints, N and N·m for the wrench, V or A for
/// the analog inputs.
struct UrState {
  std::array<double, 6> actual_tcp_pose{};
  std::array<double, 6> actual_q{};
  std::array<double, 6> actual_tcp_force{};
  std::uint32_t runtime_state = 0;
  std::int32_t robot_mode = 0;
  std::int32_t safety_mode = 0;
  std::uint32_t safety_status_bits = 0;
  std::uint32_t robot_status_bits = 0;
  std::uint64_t digital_input_bits = 0;
  std::uint64_t digital_output_bits = 0;
  double standard_analog_input0 = 0.0;
  double standard_analog_input1 = 0.0;
  double tool_analog_input0 = 0.0;
  /// output_int_register_24: the control script's progress (the last command
  /// sequence number it completed).
  std::int32_t progress_register = 0;
  /// output_int_register_25: the phase of the pick the script runs (0 none).
  std::int32_t phase_register = 0;
  /// Packages received before this one (0 for the first).
  std::uint64_t sequence = 0;
  std::chrono::steady_clock::time_point arrival;
};

/// safety_mode values (the UR RTDE guide).
enum class UrSafetyMode : std::int32_t {
  kNormal = 1,
  kReduced = 2,
  kProtectiveStop = 3,
  kRecovery = 4,
  kSafeguardStop = 5,
  kSystemEmergencyStop = 6,
  kRobotEmergencyStop = 7,
  kViolation = 8,
  kFault = 9,
  kValidateJointId = 10,
  kUndefined = 11,
  kAutomaticModeSafeguardStop = 12,
  kSystemThreePositionEnablingStop = 13,
};

/// safety_status_bits.
inline constexpr std::uint32_t kSafetyNormalBit = 1u << 0;
inline constexpr std::uint32_t kSafetyReducedBit = 1u << 1;
inline constexpr std::uint32_t kSafetyProtectiveStopBit = 1u << 2;
inline constexpr std::uint32_t kSafetyRecoveryBit = 1u << 3;
inline constexpr std::uint32_t kSafetySafeguardStopBit = 1u << 4;
inline constexpr std::uint32_t kSafetySystemEmergencyStopBit = 1u << 5;
inline constexpr std::uint32_t kSafetyRobotEmergencyStopBit = 1u << 6;
inline constexpr std::uint32_t kSafetyEmergencyStopBit = 1u << 7;
inline constexpr std::uint32_t kSafetyViolationBit = 1u << 8;
inline constexpr std::uint32_t kSafetyFaultBit = 1u << 9;
inline constexpr std::uint32_t kSafetyStoppedDueToSafetyBit = 1u << 10;
/// robot_status_bits.
inline constexpr std::uint32_t kRobotPowerOnBit = 1u << 0;
inline constexpr std::uint32_t kRobotProgramRunningBit = 1u << 1;

/// The digital outputs to write: bits whose mask bit is clear stay as they are.
struct UrDigitalOutputs {
  std::uint8_t standard_mask = 0;
  std::uint8_t standard = 0;
  std::uint8_t configurable_mask = 0;
  std::uint8_t configurable = 0;
};

class RtdeClient {
 public:
  /// A consumer of every data package (see add_consumer()).
  using ConsumerId = std::size_t;
  /// The consumer drain(out) serves.
  static constexpr ConsumerId kDefaultConsumer = 0;

  explicit RtdeClient(RtdeConfig config);
  ~RtdeClient();
  RtdeClient(const RtdeClient&) = delete;
  RtdeClient& operator=(const RtdeClient&) = delete;

  /// The handshake. Throws IoError (cannot connect, protocol 2 refused, no or
  /// malformed reply, an input IN_USE by another client) or InvalidInput (a
  /// variable NOT_FOUND on this controller, a rate it cannot stream), naming
  /// the variable. Throws StateError when already connected.
  void connect();
  /// Asks the controller to stream and starts the reader thread. Throws
  /// IoError when refused, StateError when not connected.
  void start();
  /// Asks the controller to pause the stream (the reader thread stays).
  PortStatus pause();
  /// Closes the link and joins the reader thread. Safe to call at any time.
  void disconnect();

  bool connected() const;
  UrControllerVersion controller_version() const;
  /// The latest data package, or nothing before the first.
  std::optional<UrState> latest() const;
  /// Data packages received since start().
  std::uint64_t packages_received() const;
  /// Moves every package received since the last call into `out` (appended,
  /// oldest first): what a consumer that needs every sample (the vacuum
  /// trace) reads. Returns how many.
  std::size_t drain(std::vector<UrState>& out);
  /// Packages dropped from the drain queue because nobody drained it in time.
  std::uint64_t packages_dropped() const;

  /// A second (third...) consumer of every package from now on, with a queue
  /// of its own (queue_capacity, dropping its oldest). `on_package`, if given,
  /// runs on the reader thread for each package as it arrives: it must not
  /// block (a live gauge's push). Consumers outlive reconnects. The client's
  /// calls are safe from any thread, also while another reconnects.
  ConsumerId add_consumer(std::function<void(const UrState&)> on_package = {});
  /// Once this returns, `id`'s on_package never runs again.
  void remove_consumer(ConsumerId id);
  /// drain() for consumer `id`; 0 for an unknown id.
  std::size_t drain(ConsumerId id, std::vector<UrState>& out);
  std::uint64_t packages_dropped(ConsumerId id) const;
  /// Set once the link is lost (closed, failed, quiet, or garbage), with why.
  bool lost() const;
  std::string lost_reason() const;
  /// The last text message ('M') the controller sent, if any.
  std::string last_text_message() const;

  /// Writes the command registers (the first `int_registers` / `double_registers`
  /// of the config; shorter spans leave the rest as last written). kNotActive
  /// when not streaming or lost.
  PortStatus write_registers(const std::vector<std::int32_t>& ints,
                             const std::vector<double>& doubles);
  PortStatus write_digital_outputs(const UrDigitalOutputs& outputs);

 private:
  class Link;
  class Fanout;
  RtdeConfig config_;
  std::unique_ptr<Fanout> fanout_;  // before link_: the link's reader publishes into it
  mutable std::shared_mutex link_mutex_;
  std::unique_ptr<Link> link_;
};

}  // namespace pickcell::drivers::ur
