#include "fakes/ur/fake_ur_controller.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>

#include "../../../drivers/src/ur/rtde_protocol.hpp"
#include "fakes/fake_clock.hpp"

namespace pickcell::fakes {
namespace {

namespace rtde = drivers::ur::rtde;
using rtde::VarType;

enum Kind { kRtde, kDashboard, kScript };

int listen_loopback(int& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error("socket");
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 8) != 0) {
    ::close(fd);
    throw std::runtime_error("bind/listen on loopback");
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

/// Blocking-enough send for a fake: loopback buffers take our small packages.
bool send_bytes(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n > 0) {
      p += n;
      size -= static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd pf{fd, POLLOUT, 0};
      if (::poll(&pf, 1, 100) <= 0) return false;
    } else {
      return false;
    }
  }
  return true;
}
bool send_text(int fd, const std::string& s) { return send_bytes(fd, s.data(), s.size()); }

/// The register index of `name` with `prefix` (0..47), or -1.
int register_index(const std::string& name, const std::string& prefix) {
  if (name.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 2 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return -1;
  if (digits.size() == 2 && digits[0] == '0') return -1;
  const int i = std::stoi(digits);
  return i < 48 ? i : -1;
}

std::optional<VarType> output_type(const std::string& name) {
  static const std::map<std::string, VarType> kOutputs{
      {"timestamp", VarType::kDouble},
      {"actual_TCP_pose", VarType::kVector6d},
      {"target_TCP_pose", VarType::kVector6d},
      {"actual_q", VarType::kVector6d},
      {"actual_TCP_force", VarType::kVector6d},
      {"runtime_state", VarType::kUint32},
      {"robot_mode", VarType::kInt32},
      {"safety_mode", VarType::kInt32},
      {"safety_status_bits", VarType::kUint32},
      {"robot_status_bits", VarType::kUint32},
      {"actual_digital_input_bits", VarType::kUint64},
      {"actual_digital_output_bits", VarType::kUint64},
      {"standard_analog_input0", VarType::kDouble},
      {"standard_analog_input1", VarType::kDouble},
      {"tool_analog_input0", VarType::kDouble},
  };
  if (register_index(name, "output_int_register_") >= 0) return VarType::kInt32;
  const auto it = kOutputs.find(name);
  if (it == kOutputs.end()) return std::nullopt;
  return it->second;
}

std::optional<VarType> input_type(const std::string& name) {
  if (register_index(name, "input_int_register_") >= 0) return VarType::kInt32;
  if (register_index(name, "input_double_register_") >= 0) return VarType::kDouble;
  static const std::set<std::string> kBytes{
      "standard_digital_output_mask",     "standard_digital_output",
      "configurable_digital_output_mask", "configurable_digital_output",
      "tool_digital_output_mask",         "tool_digital_output"};
  if (kBytes.count(name)) return VarType::kUint8;
  return std::nullopt;
}

std::uint32_t safety_bits(std::int32_t mode) {
  switch (mode) {
    case 1:
      return 1u << 0;
    case 2:
      return 1u << 1;
    case 3:
      return (1u << 2) | (1u << 10);
    case 4:
      return 1u << 3;
    case 5:
      return (1u << 4) | (1u << 10);
    case 6:
      return (1u << 5) | (1u << 7) | (1u << 10);
    case 7:
      return (1u << 6) | (1u << 7) | (1u << 10);
    default:
      return 1u << 10;
  }
}

const char* robot_mode_name(std::int32_t mode) {
  switch (mode) {
    case -1:
      return "NO_CONTROLLER";
    case 0:
      return "DISCONNECTED";
    case 1:
      return "CONFIRM_SAFETY";
    case 2:
      return "BOOTING";
    case 3:
      return "POWER_OFF";
    case 4:
      return "POWER_ON";
    case 5:
      return "IDLE";
    case 6:
      return "BACKDRIVE";
    case 7:
      return "RUNNING";
    default:
      return "UNKNOWN";
  }
}

const char* safety_name(std::int32_t mode) {
  switch (mode) {
    case 1:
      return "NORMAL";
    case 2:
      return "REDUCED";
    case 3:
      return "PROTECTIVE_STOP";
    case 4:
      return "RECOVERY";
    case 5:
      return "SAFEGUARD_STOP";
    case 6:
      return "SYSTEM_EMERGENCY_STOP";
    case 7:
      return "ROBOT_EMERGENCY_STOP";
    case 8:
      return "VIOLATION";
    case 9:
      return "FAULT";
    default:
      return "UNDEFINED_SAFETY_MODE";
  }
}

}  // namespace

FakeUrController::FakeUrController() {
  rtde_listen_ = listen_loopback(rtde_port_);
  dashboard_listen_ = listen_loopback(dashboard_port_);
  script_listen_ = listen_loopback(script_port_);
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe");
  thread_ = std::thread([this] { run(); });
}

FakeUrController::~FakeUrController() {
  quit_ = true;
  const char wake = 'q';
  (void)!::write(wake_[1], &wake, 1);
  thread_.join();
  for (auto& c : rtde_clients_) close_rtde(c);
  for (auto& c : dashboard_clients_) ::close(c.fd);
  for (auto& c : script_clients_) ::close(c.fd);
  for (int fd : {rtde_listen_, dashboard_listen_, script_listen_, wake_[0], wake_[1]}) ::close(fd);
}

void FakeUrController::set_accept_protocol_version(bool accept) {
  std::lock_guard lock(mutex_);
  accept_version_ = accept;
}
void FakeUrController::set_controller_version(std::uint32_t major, std::uint32_t minor,
                                              std::uint32_t bugfix, std::uint32_t build) {
  std::lock_guard lock(mutex_);
  version_ = {major, minor, bugfix, build};
}
void FakeUrController::set_input_in_use(const std::string& name) {
  std::lock_guard lock(mutex_);
  in_use_.insert(name);
}
void FakeUrController::set_variable_missing(const std::string& name) {
  std::lock_guard lock(mutex_);
  missing_.insert(name);
}
void FakeUrController::add_program(const std::string& path) {
  std::lock_guard lock(mutex_);
  programs_.insert(path);
}
void FakeUrController::set_remote_control(bool remote) {
  std::lock_guard lock(mutex_);
  remote_ = remote;
}
void FakeUrController::set_robot_mode(std::int32_t mode) {
  std::lock_guard lock(mutex_);
  robot_mode_ = mode;
}
void FakeUrController::set_tcp_pose(const std::array<double, 6>& pose) {
  std::lock_guard lock(mutex_);
  pose_ = pose;
}
void FakeUrController::set_tcp_force(const std::array<double, 6>& wrench) {
  std::lock_guard lock(mutex_);
  force_ = wrench;
}
void FakeUrController::set_analog_inputs(double standard0, double standard1, double tool0) {
  std::lock_guard lock(mutex_);
  analog_ = {standard0, standard1, tool0};
}
void FakeUrController::set_digital_inputs(std::uint64_t bits) {
  std::lock_guard lock(mutex_);
  digital_in_ = bits;
}
void FakeUrController::add_ejector(int valve_output, int blow_off_output, int analog,
                                   double vacuum_v, double tau_s) {
  if (analog < 0 || analog > 2 || !(tau_s > 0.0)) throw std::invalid_argument("add_ejector");
  std::lock_guard lock(mutex_);
  ejectors_.push_back({valve_output, blow_off_output, analog, vacuum_v, tau_s, 0.0, 0.0});
}
void FakeUrController::inject_leak(int analog, double volts_per_s) {
  std::lock_guard lock(mutex_);
  for (Ejector& e : ejectors_)
    if (e.analog == analog) {
      e.leak_v_per_s = volts_per_s;
      e.leak_since_s = now_s();
    }
}
std::array<double, 3> FakeUrController::analog_inputs() const {
  std::lock_guard lock(mutex_);
  return analog_;
}
void FakeUrController::inject_protective_stop() {
  std::lock_guard lock(mutex_);
  safety_mode_ = 3;
  if (program_state_ == "PLAYING") program_state_ = "PAUSED";
}
void FakeUrController::clear_protective_stop() {
  std::lock_guard lock(mutex_);
  safety_mode_ = 1;
}
void FakeUrController::drop_connections() {
  drop_ = true;
  const char c = 'd';
  (void)!::write(wake_[1], &c, 1);
  // Returns once the fake's thread has closed them, so a test sees it at once.
  while (drop_) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}
void FakeUrController::inject_rtde_bytes(std::vector<std::uint8_t> bytes) {
  std::lock_guard lock(mutex_);
  inject_.insert(inject_.end(), bytes.begin(), bytes.end());
}
void FakeUrController::stall_stream(bool stalled) { stalled_ = stalled; }

std::array<double, 6> FakeUrController::tcp_pose() const {
  std::lock_guard lock(mutex_);
  return pose_;
}
std::uint64_t FakeUrController::digital_outputs() const {
  std::lock_guard lock(mutex_);
  return digital_out_;
}
std::vector<std::int32_t> FakeUrController::int_registers() const {
  std::lock_guard lock(mutex_);
  return int_registers_;
}
std::vector<double> FakeUrController::double_registers() const {
  std::lock_guard lock(mutex_);
  return double_registers_;
}
std::string FakeUrController::program_state_word() const {
  std::lock_guard lock(mutex_);
  return program_state_;
}
double FakeUrController::stream_frequency_hz() const {
  std::lock_guard lock(mutex_);
  return frequency_hz_;
}
std::vector<std::string> FakeUrController::dashboard_commands() const {
  std::lock_guard lock(mutex_);
  return dashboard_log_;
}
int FakeUrController::watchdog_fired() const {
  std::lock_guard lock(mutex_);
  return watchdog_fired_;
}
std::vector<std::string> FakeUrController::scripts() const {
  std::lock_guard lock(mutex_);
  return scripts_;
}

void FakeUrController::run() {
  while (!quit_) {
    if (drop_) {
      for (auto& c : rtde_clients_) close_rtde(c);
      for (auto& c : dashboard_clients_) ::close(c.fd);
      rtde_clients_.clear();
      dashboard_clients_.clear();
      drop_ = false;
    }
    std::vector<pollfd> fds{{wake_[0], POLLIN, 0},
                            {rtde_listen_, POLLIN, 0},
                            {dashboard_listen_, POLLIN, 0},
                            {script_listen_, POLLIN, 0}};
    for (auto& c : rtde_clients_) fds.push_back({c.fd, POLLIN, 0});
    for (auto& c : dashboard_clients_) fds.push_back({c.fd, POLLIN, 0});
    for (auto& c : script_clients_) fds.push_back({c.fd, POLLIN, 0});

    // Sleep until the next data package is due (at most 10 ms, for the model).
    double wait_s = 0.01;
    const double t = now_s();
    for (const auto& c : rtde_clients_)
      if (c.started && !stalled_) wait_s = std::min(wait_s, std::max(0.0, c.next_send_s - t));
    timespec ts{static_cast<time_t>(wait_s),
                static_cast<long>((wait_s - std::floor(wait_s)) * 1e9)};
    if (::ppoll(fds.data(), fds.size(), &ts, nullptr) < 0 && errno != EINTR) break;

    if (fds[0].revents & POLLIN) {
      char buf[64];
      while (::read(wake_[0], buf, sizeof buf) > 0) {
      }
    }
    if (fds[1].revents & POLLIN) accept_on(rtde_listen_, kRtde);
    if (fds[2].revents & POLLIN) accept_on(dashboard_listen_, kDashboard);
    if (fds[3].revents & POLLIN) accept_on(script_listen_, kScript);

    std::size_t i = 4;
    const std::size_t n_rtde = rtde_clients_.size();
    const std::size_t n_dash = dashboard_clients_.size();
    const std::size_t n_script = script_clients_.size();
    for (std::size_t k = 0; k < n_rtde && i < fds.size(); ++k, ++i)
      if (fds[i].revents) serve_rtde(rtde_clients_[k]);
    for (std::size_t k = 0; k < n_dash && i < fds.size(); ++k, ++i)
      if (fds[i].revents) serve_dashboard(dashboard_clients_[k]);
    for (std::size_t k = 0; k < n_script && i < fds.size(); ++k, ++i)
      if (fds[i].revents) serve_script(script_clients_[k]);

    const double now = now_s();
    step_model(now);
    for (auto& c : rtde_clients_) {
      if (c.fd < 0 || !c.started || stalled_) continue;
      const double period = 1.0 / c.frequency_hz;
      if (now + 50e-6 < c.next_send_s) continue;
      send_data(c);
      c.next_send_s += period;
      // Far behind (a stalled fake): restart the schedule rather than burst.
      if (now - c.next_send_s > 0.1) c.next_send_s = now + period;
    }
    // Closed clients go; their inputs are free again.
    rtde_clients_.erase(std::remove_if(rtde_clients_.begin(), rtde_clients_.end(),
                                       [](const RtdeClientState& c) { return c.fd < 0; }),
                        rtde_clients_.end());
    for (auto* list : {&dashboard_clients_, &script_clients_})
      list->erase(
          std::remove_if(list->begin(), list->end(), [](const LineClient& c) { return c.fd < 0; }),
          list->end());
  }
}

void FakeUrController::accept_on(int listen_fd, int kind) {
  const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (kind == kRtde) {
    RtdeClientState c;
    c.fd = fd;
    rtde_clients_.push_back(std::move(c));
  } else if (kind == kDashboard) {
    send_text(fd, "Connected: Universal Robots Dashboard Server\n");
    dashboard_clients_.push_back({fd, {}});
  } else {
    // The real port streams the robot state at once; clients read some of it
    // before closing. A fixed 100-byte package stands in for it.
    std::string state(100, '\0');
    state[3] = 100;
    send_text(fd, state);
    script_clients_.push_back({fd, {}});
  }
}

void FakeUrController::close_rtde(RtdeClientState& c) {
  if (c.fd < 0) return;
  ::close(c.fd);
  c.fd = -1;
}

void FakeUrController::serve_rtde(RtdeClientState& c) {
  std::uint8_t buf[4096];
  const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
  if (n <= 0) {
    if (n == 0 || (errno != EAGAIN && errno != EINTR)) close_rtde(c);
    return;
  }
  c.in.insert(c.in.end(), buf, buf + n);
  // The fake frames by hand (not with the decoder under test) so that a
  // decoder bug cannot hide on both sides.
  while (c.fd >= 0 && c.in.size() >= 3) {
    const std::size_t size = (static_cast<std::size_t>(c.in[0]) << 8) | c.in[1];
    if (size < 3 || size > rtde::kMaxPackageSize) {
      close_rtde(c);
      return;
    }
    if (c.in.size() < size) return;
    const char type = static_cast<char>(c.in[2]);
    const std::vector<std::uint8_t> payload(c.in.begin() + 3, c.in.begin() + size);
    c.in.erase(c.in.begin(), c.in.begin() + size);
    if (!handle_rtde(c, type, payload)) close_rtde(c);
  }
}

bool FakeUrController::handle_rtde(RtdeClientState& c, char type,
                                   const std::vector<std::uint8_t>& payload) {
  std::unique_lock lock(mutex_);
  switch (type) {
    case 'V': {
      const auto v = rtde::decode_request_protocol_version(payload);
      const bool ok = v && *v == 2 && accept_version_;
      lock.unlock();
      return send_bytes(
          c.fd, rtde::encode_accepted(rtde::PackageType::kRequestProtocolVersion, ok).data(), 4);
    }
    case 'v': {
      const auto b =
          rtde::encode_controller_version({version_[0], version_[1], version_[2], version_[3]});
      lock.unlock();
      return send_bytes(c.fd, b.data(), b.size());
    }
    case 'O': {
      const auto r = rtde::decode_setup_outputs(payload);
      if (!r) return false;
      rtde::SetupReply reply;
      bool ok =
          r->frequency_hz > 0.0 && r->frequency_hz <= 500.0 && !r->names.empty() && !c.started;
      std::vector<int> types;
      for (const std::string& name : r->names) {
        const auto t = missing_.count(name) ? std::nullopt : output_type(name);
        reply.types.emplace_back(t ? std::string(rtde::to_string(*t))
                                   : std::string(rtde::kNotFound));
        if (t) types.push_back(static_cast<int>(*t));
        ok = ok && t.has_value();
      }
      if (ok) {
        reply.recipe_id = 1;
        c.outputs = r->names;
        c.output_types = types;
        c.frequency_hz = r->frequency_hz;
        frequency_hz_ = r->frequency_hz;
      }
      lock.unlock();
      const auto b = rtde::encode_setup_reply(rtde::PackageType::kSetupOutputs, reply);
      return send_bytes(c.fd, b.data(), b.size());
    }
    case 'I': {
      const auto names = rtde::decode_setup_inputs(payload);
      rtde::SetupReply reply;
      Recipe recipe;
      bool ok = !names.empty() && !c.started;
      for (const std::string& name : names) {
        bool held_elsewhere = in_use_.count(name) > 0;
        for (const auto& other : rtde_clients_)
          if (&other != &c && other.held.count(name)) held_elsewhere = true;
        const auto t = missing_.count(name) ? std::nullopt : input_type(name);
        if (held_elsewhere) {
          reply.types.emplace_back(rtde::kInUse);
          ok = false;
        } else if (!t) {
          reply.types.emplace_back(rtde::kNotFound);
          ok = false;
        } else {
          reply.types.emplace_back(rtde::to_string(*t));
          recipe.names.push_back(name);
          recipe.types.push_back(static_cast<int>(*t));
        }
      }
      if (ok && c.inputs.size() < 255) {
        reply.recipe_id = static_cast<std::uint8_t>(c.inputs.size() + 1);
        for (const auto& name : recipe.names) c.held.insert(name);
        c.inputs[reply.recipe_id] = std::move(recipe);
      }
      lock.unlock();
      const auto b = rtde::encode_setup_reply(rtde::PackageType::kSetupInputs, reply);
      return send_bytes(c.fd, b.data(), b.size());
    }
    case 'S': {
      const bool ok = !c.outputs.empty();
      if (ok) {
        c.started = true;
        c.next_send_s = now_s();
      }
      lock.unlock();
      return send_bytes(c.fd, rtde::encode_accepted(rtde::PackageType::kStart, ok).data(), 4);
    }
    case 'P': {
      c.started = false;
      lock.unlock();
      return send_bytes(c.fd, rtde::encode_accepted(rtde::PackageType::kPause, true).data(), 4);
    }
    case 'U': {
      if (payload.empty()) return false;
      const auto it = c.inputs.find(payload[0]);
      if (it == c.inputs.end()) return false;
      std::vector<VarType> types;
      for (int t : it->second.types) types.push_back(static_cast<VarType>(t));
      const auto d = rtde::decode_data_package(payload, types);
      if (!d) return false;
      if (std::find(it->second.names.begin(), it->second.names.end(), "input_int_register_24") !=
          it->second.names.end())
        last_command_s_ = now_s();
      std::map<std::string, std::uint8_t> bytes;
      for (std::size_t k = 0; k < d->values.size(); ++k) {
        const std::string& name = it->second.names[k];
        if (int r = register_index(name, "input_int_register_"); r >= 0)
          int_registers_[static_cast<std::size_t>(r)] = std::get<std::int32_t>(d->values[k]);
        else if (int r2 = register_index(name, "input_double_register_"); r2 >= 0)
          double_registers_[static_cast<std::size_t>(r2)] = std::get<double>(d->values[k]);
        else
          bytes[name] = std::get<std::uint8_t>(d->values[k]);
      }
      const auto apply = [&](const std::string& group, int shift) {
        const auto mask = bytes.find(group + "_mask");
        const auto value = bytes.find(group);
        if (mask == bytes.end() || value == bytes.end()) return;
        const std::uint64_t m = static_cast<std::uint64_t>(mask->second) << shift;
        const std::uint64_t v = static_cast<std::uint64_t>(value->second) << shift;
        digital_out_ = (digital_out_ & ~m) | (v & m);
      };
      apply("standard_digital_output", 0);
      apply("configurable_digital_output", 8);
      apply("tool_digital_output", 16);
      return true;
    }
    case 'M':
      return true;
    default:
      return false;  // an unknown type: a real controller drops such a client
  }
}

void FakeUrController::send_data(RtdeClientState& c) {
  rtde::DataPackage d;
  d.recipe_id = 1;
  {
    std::lock_guard lock(mutex_);
    const std::uint32_t runtime = program_state_ == "PLAYING"  ? 2u
                                  : program_state_ == "PAUSED" ? 4u
                                                               : 1u;
    std::uint32_t status = robot_mode_ >= 4 ? 1u : 0u;
    if (program_state_ == "PLAYING") status |= 2u;
    // Not kinematics: joint values that move when the TCP moves.
    const std::array<double, 6> q{pose_[0], pose_[1], pose_[2], pose_[3], pose_[4], pose_[5]};
    for (const std::string& name : c.outputs) {
      if (name == "timestamp")
        d.values.emplace_back(now_s());
      else if (name == "actual_TCP_pose" || name == "target_TCP_pose")
        d.values.emplace_back(pose_);
      else if (name == "actual_q")
        d.values.emplace_back(q);
      else if (name == "actual_TCP_force")
        d.values.emplace_back(force_);
      else if (name == "runtime_state")
        d.values.emplace_back(runtime);
      else if (name == "robot_mode")
        d.values.emplace_back(robot_mode_);
      else if (name == "safety_mode")
        d.values.emplace_back(safety_mode_);
      else if (name == "safety_status_bits")
        d.values.emplace_back(safety_bits(safety_mode_));
      else if (name == "robot_status_bits")
        d.values.emplace_back(status);
      else if (name == "actual_digital_input_bits")
        d.values.emplace_back(digital_in_);
      else if (name == "actual_digital_output_bits")
        d.values.emplace_back(digital_out_);
      else if (name == "standard_analog_input0")
        d.values.emplace_back(analog_[0]);
      else if (name == "standard_analog_input1")
        d.values.emplace_back(analog_[1]);
      else if (name == "tool_analog_input0")
        d.values.emplace_back(analog_[2]);
      else if (const int r = register_index(name, "output_int_register_"); r >= 0)
        d.values.emplace_back(output_int_registers_[static_cast<std::size_t>(r)]);
    }
  }
  std::vector<std::uint8_t> injected;
  {
    std::lock_guard lock(mutex_);
    injected.swap(inject_);
  }
  if (!injected.empty() && !send_bytes(c.fd, injected.data(), injected.size())) {
    close_rtde(c);
    return;
  }
  const auto b = rtde::encode_data_package(d);
  if (!send_bytes(c.fd, b.data(), b.size())) {
    close_rtde(c);
    return;
  }
  ++packages_sent_;
}

void FakeUrController::step_model(double now) {
  std::lock_guard lock(mutex_);
  const double dt = last_step_s_ < 0.0 ? 0.0 : now - last_step_s_;
  last_step_s_ = now;
  // The ejectors: first-order toward the level their outputs ask for.
  for (const Ejector& e : ejectors_) {
    const bool valve = (digital_out_ >> e.valve) & 1u;
    const bool blow = (digital_out_ >> e.blow_off) & 1u;
    double target = 0.0;
    double tau = e.tau_s;
    if (blow) {
      tau = e.tau_s / 5.0;
    } else if (valve) {
      const double leaked = e.leak_v_per_s > 0.0 ? e.leak_v_per_s * (now - e.leak_since_s) : 0.0;
      target = std::max(0.0, e.vacuum_v - leaked);
    }
    double& v = analog_[static_cast<std::size_t>(e.analog)];
    v += (target - v) * (1.0 - std::exp(-dt / tau));
  }
  // The control script's rtde_set_watchdog: no command package in time stops it.
  if (watchdog_s_ > 0.0 && program_state_ == "PLAYING" && last_command_s_ > 0.0 &&
      now - last_command_s_ > watchdog_s_) {
    program_state_ = "STOPPED";
    ++watchdog_fired_;
  }
  if (program_state_ != "PLAYING" || safety_mode_ != 1 || robot_mode_ != 7) return;
  const std::int32_t seq = int_registers_[24];
  if (seq == 0 || output_int_registers_[24] == seq) return;
  const auto reg = [&](int i) { return double_registers_[static_cast<std::size_t>(i)]; };
  // A pick (input_int_register_25 == 1) runs four segments as the control
  // script does, with output_int_register_25 naming the one running.
  const bool pick = int_registers_[25] == 1;
  std::int32_t& phase = output_int_registers_[25];
  if (pick && phase == 0) {
    phase = 1;
    dwell_until_s_ = -1.0;  // a pick stopped in its dwell leaves none for the next
  }
  std::array<double, 6> target{reg(24), reg(25), reg(26), reg(27), reg(28), reg(29)};
  if (pick && phase == 1) target = {reg(32), reg(33), reg(34), reg(27), reg(28), reg(29)};
  if (pick && phase == 3) target = {reg(35), reg(36), reg(37), reg(27), reg(28), reg(29)};
  if (pick && phase == 4) target = {reg(38), reg(39), reg(40), reg(41), reg(42), reg(43)};
  const double speed = reg(30) > 0.0 ? reg(30) : 0.25;
  const double dist =
      std::sqrt(std::pow(target[0] - pose_[0], 2) + std::pow(target[1] - pose_[1], 2) +
                std::pow(target[2] - pose_[2], 2));
  const double step = speed * dt;
  if (dist > step && dist != 0.0) {
    const double f = step / dist;
    for (std::size_t k = 0; k < 6; ++k) pose_[k] += f * (target[k] - pose_[k]);
    return;
  }
  pose_ = target;
  if (pick) {
    const int out = int_registers_[26];
    const std::uint64_t bit = (out >= 0 && out < 16) ? (std::uint64_t{1} << out) : 0;
    if (phase == 2) {
      digital_out_ |= bit;  // set_vacuum(out, True) at the grasp
      // sleep(reg(44)): the arm stays at the grasp with the vacuum on.
      if (dwell_until_s_ < 0.0) dwell_until_s_ = now + std::max(0.0, reg(44));
      if (now < dwell_until_s_) return;
      dwell_until_s_ = -1.0;
    }
    if (phase == 4) digital_out_ &= ~bit;  // and off at the place
    if (phase < 4) {
      ++phase;
      return;
    }
    phase = 0;
  }
  output_int_registers_[24] = seq;  // the script's progress
}

void FakeUrController::serve_dashboard(LineClient& c) {
  char buf[1024];
  const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
  if (n <= 0) {
    if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      ::close(c.fd);
      c.fd = -1;
    }
    return;
  }
  c.in.append(buf, static_cast<std::size_t>(n));
  std::size_t nl;
  while ((nl = c.in.find('\n')) != std::string::npos) {
    std::string line = c.in.substr(0, nl);
    c.in.erase(0, nl + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!send_text(c.fd, dashboard_reply(line) + "\n")) {
      ::close(c.fd);
      c.fd = -1;
      return;
    }
  }
  if (c.in.size() > 4096) {
    ::close(c.fd);
    c.fd = -1;
  }
}

std::string FakeUrController::dashboard_reply(const std::string& command) {
  std::lock_guard lock(mutex_);
  dashboard_log_.push_back(command);
  if (command == "robotmode") return std::string("Robotmode: ") + robot_mode_name(robot_mode_);
  if (command == "safetystatus") return std::string("Safetystatus: ") + safety_name(safety_mode_);
  if (command == "safetymode") return std::string("Safetymode: ") + safety_name(safety_mode_);
  if (command == "programState") return program_state_ + " " + program_;
  if (command == "is in remote control") return remote_ ? "true" : "false";
  if (command.rfind("load ", 0) == 0) {
    const std::string path = command.substr(5);
    if (!remote_) return "Failed to execute: " + command;
    if (!programs_.count(path)) return "File not found: " + path;
    program_ = path;
    program_state_ = "STOPPED";
    return "Loading program: " + path;
  }
  if (command == "play") {
    if (!remote_ || program_.empty() || robot_mode_ != 7 || safety_mode_ != 1)
      return "Failed to execute: play";
    program_state_ = "PLAYING";
    return "Starting program";
  }
  if (command == "stop") {
    if (!remote_) return "Failed to execute: stop";
    program_state_ = "STOPPED";
    return "Stopped";
  }
  // What the real server says to the commands pickcell must never send; the
  // fake only logs them, and changes nothing.
  if (command == "power on") return "Powering on";
  if (command == "brake release") return "Brake releasing";
  if (command == "unlock protective stop") return "Protective stop releasing";
  if (command == "close safety popup") return "closing safety popup";
  return "could not understand: '" + command + "'";
}

void FakeUrController::serve_script(LineClient& c) {
  char buf[4096];
  const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
  if (n <= 0) {
    if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      ::close(c.fd);
      c.fd = -1;
    }
    return;
  }
  c.in.append(buf, static_cast<std::size_t>(n));
  // A program is complete at a line that is `end` in column 0.
  std::size_t start = 0;
  while (true) {
    const std::size_t nl = c.in.find('\n', start);
    if (nl == std::string::npos) break;
    std::string line = c.in.substr(start, nl - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    start = nl + 1;
    if (line == "end" || line.rfind("end ", 0) == 0 || line.rfind("end#", 0) == 0) {
      std::lock_guard lock(mutex_);
      const std::string script = c.in.substr(0, start);
      scripts_.push_back(script);
      // rtde_set_watchdog("input_int_register_24", <min Hz>, ...) arms the watchdog.
      const std::size_t w = script.find("rtde_set_watchdog(\"input_int_register_24\",");
      watchdog_s_ = 0.0;
      if (w != std::string::npos) {
        const double hz = std::atof(script.c_str() + script.find(',', w) + 1);
        if (hz > 0.0) watchdog_s_ = 1.0 / hz;
      }
      last_command_s_ = now_s();
      if (remote_ && robot_mode_ == 7 && safety_mode_ == 1) {
        program_state_ = "PLAYING";
        program_ = "<script>";
      }
      c.in.erase(0, start);
      start = 0;
    }
  }
  if (c.in.size() > (1u << 20)) {
    ::close(c.fd);
    c.fd = -1;
  }
}

}  // namespace pickcell::fakes
