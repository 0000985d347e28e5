#include "pickcell/drivers/modbus_encoder/modbus_encoder_conveyor.hpp"

#include <modbus/modbus.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <numbers>
#include <optional>
#include <thread>

#include "../steady_seconds.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::drivers {
namespace {

using Steady = std::chrono::steady_clock;

void check_range(double v, double lo, double hi, const char* field) {
  if (!(v >= lo && v <= hi)) {
    char what[160];
    std::snprintf(what, sizeof what, "%s must be %g to %g", field + 1, lo, hi);
    throw InvalidInput(what, field);
  }
}

}  // namespace

void validate(const ModbusEncoderConfig& c) {
  if (c.host.empty()) throw InvalidInput("host is required", "/host");
  check_range(c.port, 1, 65535, "/port");
  check_range(c.unit, 0, 247, "/unit");
  check_range(c.count_register, 0, 65534, "/count_register");
  check_range(c.pulses_per_rev, 1, 1e6, "/pulses_per_rev");
  check_range(c.roller_diameter_m, 0.005, 1.0, "/roller_diameter_m");
  check_range(c.poll_rate_hz, 1.0, 1000.0, "/poll_rate_hz");
  check_range(c.response_timeout_s, 0.001, 5.0, "/response_timeout_s");
  check_range(c.stale_after_s, 0.005, 10.0, "/stale_after_s");
  check_range(c.speed_window_s, 0.01, 5.0, "/speed_window_s");
}

/// The connection and the thread that owns it; the thread only reads and
/// stores, read() takes the latest under a short lock.
class ModbusEncoderConveyor::Poller {
 public:
  explicit Poller(const ModbusEncoderConfig& config)
      : config_(config),
        where_("the encoder at " + config.host + ":" + std::to_string(config.port)),
        metres_per_pulse_(std::numbers::pi * config.roller_diameter_m / config.pulses_per_rev) {
    ctx_ = modbus_new_tcp(config.host.c_str(), config.port);
    if (!ctx_) throw IoError("cannot set up a Modbus connection to " + where_);
    const auto timeout_us = static_cast<std::uint32_t>(config.response_timeout_s * 1e6);
    modbus_set_response_timeout(ctx_, timeout_us / 1000000, timeout_us % 1000000);
    if (modbus_set_slave(ctx_, config.unit) != 0 || modbus_connect(ctx_) != 0) {
      modbus_free(ctx_);
      throw IoError("cannot reach " + where_);
    }
    if (!read_raw()) {
      close();
      throw IoError(where_ + " does not answer for holding registers " +
                    std::to_string(config.count_register) + "-" +
                    std::to_string(config.count_register + 1));
    }
  }

  ~Poller() {
    stop();
    close();
  }

  /// Counts from zero at the first poll from now on.
  void start() {
    {
      std::lock_guard lock(mutex_);
      latest_.reset();
      window_.clear();
      last_raw_.reset();
      count_ = 0;
    }
    quit_ = false;
    thread_ = std::thread([this] { run(); });
  }

  void stop() {
    quit_ = true;
    if (thread_.joinable()) thread_.join();
  }

  struct Sample {
    std::int64_t count = 0;
    double speed_m_per_s = 0.0;
    Steady::time_point at;
  };
  std::optional<Sample> latest() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  std::optional<std::string> lost() const {
    std::lock_guard lock(mutex_);
    return lost_;
  }

 private:
  std::optional<std::uint32_t> read_raw() {
    std::uint16_t regs[2] = {0, 0};
    if (modbus_read_registers(ctx_, config_.count_register, 2, regs) != 2) return std::nullopt;
    const std::uint32_t hi = config_.low_word_first ? regs[1] : regs[0];
    const std::uint32_t lo = config_.low_word_first ? regs[0] : regs[1];
    return (hi << 16) | lo;
  }

  void run() {
    const auto period = std::chrono::duration_cast<Steady::duration>(
        std::chrono::duration<double>(1.0 / config_.poll_rate_hz));
    auto next = Steady::now();
    int failures = 0;
    while (!quit_) {
      const auto raw = read_raw();
      const Steady::time_point now = Steady::now();
      if (!raw) {
        // One lost answer is a timeout; a connection that keeps failing is gone.
        if (++failures >= 3) {
          std::lock_guard lock(mutex_);
          lost_ = where_ + " stopped answering (the connection failed 3 times running)";
          return;
        }
      } else {
        failures = 0;
        take(*raw, now);
      }
      next += period;
      if (next < Steady::now()) next = Steady::now();
      std::this_thread::sleep_until(next);
    }
  }

  void take(std::uint32_t raw, Steady::time_point now) {
    std::lock_guard lock(mutex_);
    // The 32-bit count wraps: the difference as a signed 32-bit step unwraps it.
    if (last_raw_) count_ += static_cast<std::int32_t>(raw - *last_raw_);
    last_raw_ = raw;
    window_.push_back({count_, 0.0, now});
    while (window_.size() > 2 && seconds(now - window_.front().at) > config_.speed_window_s)
      window_.pop_front();
    Sample s{count_, 0.0, now};
    const double span_s = seconds(now - window_.front().at);
    if (span_s > 0.0)
      s.speed_m_per_s =
          static_cast<double>(count_ - window_.front().count) * metres_per_pulse_ / span_s;
    latest_ = s;
  }

  void close() {
    if (!ctx_) return;
    modbus_close(ctx_);
    modbus_free(ctx_);
    ctx_ = nullptr;
  }

  const ModbusEncoderConfig& config_;
  std::string where_;
  double metres_per_pulse_;
  modbus_t* ctx_ = nullptr;
  std::thread thread_;
  std::atomic<bool> quit_{false};
  mutable std::mutex mutex_;
  std::optional<std::uint32_t> last_raw_;
  std::int64_t count_ = 0;
  std::deque<Sample> window_;
  std::optional<Sample> latest_;
  std::optional<std::string> lost_;
};

ModbusEncoderConveyor::ModbusEncoderConveyor(ModbusEncoderConfig config, const CellClock& clock)
    : Conveyor("conveyor"), config_(std::move(config)), clock_(clock) {
  validate(config_);
}

ModbusEncoderConveyor::~ModbusEncoderConveyor() = default;

void ModbusEncoderConveyor::on_configure() {
  poller_.reset();
  poller_ = std::make_unique<Poller>(config_);
}

void ModbusEncoderConveyor::on_activate() {
  poller_->start();
  // The first count is the zero: wait for it, so the cycle's first read is one.
  const auto deadline = Steady::now() + std::chrono::seconds(1);
  while (!poller_->latest()) {
    if (auto lost = poller_->lost()) throw IoError(*lost);
    if (Steady::now() > deadline) {
      poller_->stop();
      throw IoError("the encoder sent no count within 1 s of activation");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void ModbusEncoderConveyor::on_deactivate() {
  if (poller_) poller_->stop();
}

ConveyorReading ModbusEncoderConveyor::read() {
  ConveyorReading r;
  r.t_s = clock_.now_s();
  if (!active() || !poller_) {
    r.status = PortStatus::kNotActive;
    return r;
  }
  if (auto lost = poller_->lost()) {
    fail(*lost);
    r.status = PortStatus::kFault;
    return r;
  }
  const auto s = poller_->latest();
  const double age_s = s ? seconds(Steady::now() - s->at) : 1e9;
  if (!s || age_s > config_.stale_after_s) {
    r.status = PortStatus::kTimeout;
    return r;
  }
  r.t_s -= age_s;
  r.encoder_count = s->count;
  r.speed_m_per_s = s->speed_m_per_s;
  return r;
}

std::string ModbusEncoderConveyor::lost_reason() const {
  if (!poller_) return {};
  return poller_->lost().value_or(std::string{});
}

}  // namespace pickcell::drivers
