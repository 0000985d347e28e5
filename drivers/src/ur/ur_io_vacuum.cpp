#include "pickcell/drivers/ur/ur_io_vacuum.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/ur/ur_robot_arm.hpp"

namespace pickcell::drivers::ur {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kOutputCount = 16;  // 0..7 standard, 8..15 configurable
constexpr std::size_t kMaxCups = 3;

std::string at_index(const std::string& field, std::size_t i) {
  return "/" + field + "/" + std::to_string(i);
}

}  // namespace

const std::vector<std::string>& ur_analog_input_names() {
  static const std::vector<std::string> names{"standard_analog_input0", "standard_analog_input1",
                                              "tool_analog_input0"};
  return names;
}

void validate(const UrIoVacuumConfig& c) {
  if (c.valves.empty() || c.valves.size() > kMaxCups)
    throw InvalidInput("valves must name 1 to 3 digital outputs, one per cup", "/valves");
  if (c.blow_off.size() != c.valves.size())
    throw InvalidInput("blow_off must name one output per cup (" + std::to_string(c.valves.size()) +
                           ", as valves)",
                       "/blow_off");
  if (c.sensors.size() != c.valves.size())
    throw InvalidInput("sensors must name one analog input per cup (" +
                           std::to_string(c.valves.size()) + ", as valves)",
                       "/sensors");
  std::vector<int> used;
  const auto check_output = [&](const std::vector<int>& list, const std::string& field) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (list[i] < 0 || list[i] >= kOutputCount)
        throw InvalidInput(field + " outputs must be 0..7 (standard) or 8..15 (configurable)",
                           at_index(field, i));
      if (std::find(used.begin(), used.end(), list[i]) != used.end())
        throw InvalidInput("digital output " + std::to_string(list[i]) + " is named twice",
                           at_index(field, i));
      used.push_back(list[i]);
    }
  };
  check_output(c.valves, "valves");
  check_output(c.blow_off, "blow_off");
  const auto& names = ur_analog_input_names();
  for (std::size_t i = 0; i < c.sensors.size(); ++i) {
    if (std::find(names.begin(), names.end(), c.sensors[i]) == names.end())
      throw InvalidInput("sensor \"" + c.sensors[i] +
                             "\" is not an analog input; known: standard_analog_input0, "
                             "standard_analog_input1, tool_analog_input0",
                         at_index("sensors", i));
    if (std::count(c.sensors.begin(), c.sensors.begin() + static_cast<std::ptrdiff_t>(i),
                   c.sensors[i]) > 0)
      throw InvalidInput("sensor " + c.sensors[i] + " is named twice", at_index("sensors", i));
  }
  if (!std::isfinite(c.volts_to_pa[0]) || c.volts_to_pa[0] == 0.0 ||
      std::abs(c.volts_to_pa[0]) > 1e7)
    throw InvalidInput("volts_to_pa's scale must be non-zero, at most 1e7 Pa/V", "/volts_to_pa/0");
  if (!std::isfinite(c.volts_to_pa[1]) || std::abs(c.volts_to_pa[1]) > 1e7)
    throw InvalidInput("volts_to_pa's offset must be at most 1e7 Pa", "/volts_to_pa/1");
  if (!(c.blow_off_s >= 0.01 && c.blow_off_s <= 5.0))
    throw InvalidInput("blow_off_s must be 0.01 to 5", "/blow_off_s");
}

double analog_input_volts(const UrState& s, const std::string& sensor) {
  if (sensor == "standard_analog_input0") return s.standard_analog_input0;
  if (sensor == "standard_analog_input1") return s.standard_analog_input1;
  if (sensor == "tool_analog_input0") return s.tool_analog_input0;
  throw InvalidInput("sensor \"" + sensor + "\" is not an analog input");
}

std::vector<float> cup_vacuum_pa(const UrIoVacuumConfig& c, const UrState& s) {
  std::vector<float> pa;
  for (const std::string& sensor : c.sensors)
    pa.push_back(
        static_cast<float>(c.volts_to_pa[0] * analog_input_volts(s, sensor) + c.volts_to_pa[1]));
  return pa;
}

UrDigitalOutputs masked_outputs(const std::vector<std::pair<int, bool>>& outputs) {
  UrDigitalOutputs o;
  for (const auto& [bit, on] : outputs) {
    if (bit < 0 || bit >= kOutputCount)
      throw InvalidInput("digital output " + std::to_string(bit) + " is not 0..15");
    std::uint8_t& mask = bit < 8 ? o.standard_mask : o.configurable_mask;
    std::uint8_t& value = bit < 8 ? o.standard : o.configurable;
    const auto b = static_cast<std::uint8_t>(1u << (bit % 8));
    mask = static_cast<std::uint8_t>(mask | b);
    value = static_cast<std::uint8_t>(on ? (value | b) : (value & ~b));
  }
  return o;
}

/// The timer thread that ends blow-off pulses, so that blow_off() returns at
/// once.
class UrIoVacuum::Pulses {
 public:
  Pulses(std::size_t cups, std::function<void(std::size_t)> end_pulse)
      : until_(cups), end_pulse_(std::move(end_pulse)), thread_([this] { run(); }) {}
  ~Pulses() {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void start(std::size_t cup, Clock::time_point until) {
    {
      std::lock_guard lock(mutex_);
      until_.at(cup) = until;
    }
    cv_.notify_all();
  }
  void cancel(std::size_t cup) {
    std::lock_guard lock(mutex_);
    until_.at(cup).reset();
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    while (!quit_) {
      std::optional<Clock::time_point> next;
      for (const auto& u : until_)
        if (u && (!next || *u < *next)) next = u;
      if (!next) {
        cv_.wait(lock);
        continue;
      }
      if (cv_.wait_until(lock, *next) != std::cv_status::timeout) continue;
      const Clock::time_point now = Clock::now();
      for (std::size_t cup = 0; cup < until_.size(); ++cup) {
        if (!until_[cup] || *until_[cup] > now) continue;
        until_[cup].reset();
        lock.unlock();
        end_pulse_(cup);
        lock.lock();
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  bool quit_ = false;
  std::vector<std::optional<Clock::time_point>> until_;
  std::function<void(std::size_t)> end_pulse_;
  std::thread thread_;
};

UrIoVacuum::UrIoVacuum(UrIoVacuumConfig config, UrRobotArm& arm, std::string name)
    : VacuumSystem(std::move(name)), config_((validate(config), std::move(config))), arm_(arm) {}

UrIoVacuum::~UrIoVacuum() {
  pulses_.reset();
  if (has_consumer_) arm_.rtde().remove_consumer(consumer_);
}

std::size_t UrIoVacuum::cup_count() const { return config_.valves.size(); }

double UrIoVacuum::sample_rate_hz() const { return arm_.config().rtde.frequency_hz; }

void UrIoVacuum::set_live_tap(BoundedQueue<VacuumSample>* tap) { tap_ = tap; }

std::uint64_t UrIoVacuum::packages_dropped() const {
  return has_consumer_ ? arm_.rtde().packages_dropped(consumer_) : 0;
}

void UrIoVacuum::on_configure() {
  if (!arm_.rtde().connected())
    throw IoError(
        "the ur-io vacuum rides on the robot's RTDE link, which is not connected: configure "
        "the robot first" +
        (arm_.rtde().lost() ? " (lost: " + arm_.rtde().lost_reason() + ")" : std::string{}));
  if (!has_consumer_) {
    // The live tap's feed, on the RTDE reader thread: a push never waits.
    consumer_ = arm_.rtde().add_consumer([this](const UrState& s) {
      BoundedQueue<VacuumSample>* tap = tap_;
      if (!tap || !streaming_) return;
      const double t = arm_.cell_time_s(s.arrival);
      const std::vector<float> pa = cup_vacuum_pa(config_, s);
      for (std::size_t cup = 0; cup < pa.size(); ++cup)
        tap->push({t, static_cast<std::uint8_t>(cup), pa[cup]});
    });
    has_consumer_ = true;
  }
}

void UrIoVacuum::on_activate() {
  if (arm_.rtde().lost()) throw IoError("RTDE link lost: " + arm_.rtde().lost_reason());
  std::vector<UrState> stale;
  arm_.rtde().drain(consumer_, stale);  // samples from before activate are not this run's
  pulses_ = std::make_unique<Pulses>(cup_count(), [this](std::size_t cup) {
    (void)arm_.rtde().write_digital_outputs(masked_outputs({{config_.blow_off[cup], false}}));
  });
  all_off();
  streaming_ = true;
}

void UrIoVacuum::on_deactivate() {
  streaming_ = false;
  pulses_.reset();
  all_off();
}

void UrIoVacuum::all_off() {
  std::vector<std::pair<int, bool>> off;
  for (std::size_t cup = 0; cup < cup_count(); ++cup) {
    off.emplace_back(config_.valves[cup], false);
    off.emplace_back(config_.blow_off[cup], false);
  }
  // Before the arm streams there is nothing to write to; the outputs are
  // written with the first command.
  (void)arm_.rtde().write_digital_outputs(masked_outputs(off));
}

PortStatus UrIoVacuum::check_link() {
  const RtdeClient& rtde = arm_.rtde();
  if (rtde.lost()) {
    fail("RTDE link lost: " + rtde.lost_reason());
    return PortStatus::kFault;
  }
  if (!rtde.connected()) {
    fail("RTDE link lost: the robot disconnected it");
    return PortStatus::kFault;
  }
  return PortStatus::kOk;
}

PortStatus UrIoVacuum::write(const std::vector<std::pair<int, bool>>& outputs) {
  if (const PortStatus s = check_link(); s != PortStatus::kOk) return s;
  const PortStatus w = arm_.rtde().write_digital_outputs(masked_outputs(outputs));
  if (w != PortStatus::kOk && check_link() != PortStatus::kOk) return PortStatus::kFault;
  return w;
}

PortStatus UrIoVacuum::set_valve(std::size_t cup, bool on) {
  if (!active()) return PortStatus::kNotActive;
  if (cup >= cup_count()) throw InvalidInput("cup " + std::to_string(cup) + " does not exist");
  pulses_->cancel(cup);
  return write({{config_.valves[cup], on}, {config_.blow_off[cup], false}});
}

PortStatus UrIoVacuum::blow_off(std::size_t cup) {
  if (!active()) return PortStatus::kNotActive;
  if (cup >= cup_count()) throw InvalidInput("cup " + std::to_string(cup) + " does not exist");
  const PortStatus s = write({{config_.valves[cup], false}, {config_.blow_off[cup], true}});
  if (s == PortStatus::kOk)
    pulses_->start(cup, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(config_.blow_off_s)));
  return s;
}

PortStatus UrIoVacuum::drain_samples(std::vector<VacuumSample>& out) {
  if (!active()) return PortStatus::kNotActive;
  std::vector<UrState> states;
  arm_.rtde().drain(consumer_, states);
  for (const UrState& s : states) {
    const double t = arm_.cell_time_s(s.arrival);
    const std::vector<float> pa = cup_vacuum_pa(config_, s);
    for (std::size_t cup = 0; cup < pa.size(); ++cup)
      out.push_back({t, static_cast<std::uint8_t>(cup), pa[cup]});
  }
  return check_link();
}

}  // namespace pickcell::drivers::ur
