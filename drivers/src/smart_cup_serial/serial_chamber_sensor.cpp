#include "pickcell/drivers/smart_cup_serial/serial_chamber_sensor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "../steady_seconds.hpp"
#include "pickcell/core/errors.hpp"
#include "pressure_line.hpp"
#include "serial_port.hpp"

namespace pickcell::drivers {

using Steady = std::chrono::steady_clock;

namespace {

constexpr char kStartCommand = 's';
constexpr char kStopCommand = 'i';
constexpr int kPollMs = 20;

}  // namespace

/// The open device and the thread that reads it. The thread only parses and
/// stores; the cycle's read() takes the latest sample under a short lock.
class SerialChamberSensor::Link {
 public:
  Link(const SmartCupSerialConfig& config) : config_(config), port_(config.device, config.baud) {
    atmosphere_.assign(config.chambers, config.atmosphere_pa);
    // A stream left running by an earlier session, and whatever it queued,
    // must not read as this session's first samples.
    port_.write_all(std::string_view(&kStopCommand, 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    port_.flush_input();
    if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0)
      throw IoError("cannot make the reader's wake pipe");
  }

  ~Link() {
    stop();
    ::close(wake_[0]);
    ::close(wake_[1]);
  }

  /// Sends the start command and reads until stopped. The bytes before the
  /// first newline are a line cut by the start, and dropped.
  void start() {
    {
      std::lock_guard lock(mutex_);
      latest_.reset();
      history_.clear();
      skipping_ = true;
      buffer_.clear();
    }
    port_.flush_input();
    if (!port_.write_all(std::string_view(&kStartCommand, 1)))
      throw IoError(config_.device + ": the start command could not be sent");
    quit_ = false;
    thread_ = std::thread([this] { run(); });
  }

  void stop() {
    if (!thread_.joinable()) return;
    quit_ = true;
    const char byte = 0;
    [[maybe_unused]] const ssize_t n = ::write(wake_[1], &byte, 1);
    thread_.join();
    port_.write_all(std::string_view(&kStopCommand, 1));
  }

  struct Sample {
    std::vector<double> pressure_pa;
    Steady::time_point at;
    std::uint64_t sequence = 0;
  };

  std::optional<Sample> latest() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  /// The samples since the last call, oldest first.
  std::vector<Sample> take_history() {
    std::lock_guard lock(mutex_);
    std::vector<Sample> out(history_.begin(), history_.end());
    history_.clear();
    return out;
  }
  std::optional<std::string> gone() const {
    std::lock_guard lock(mutex_);
    return gone_;
  }
  SerialLinkCounters counters() const {
    std::lock_guard lock(mutex_);
    return counters_;
  }

  std::vector<double> atmosphere_;

 private:
  void run() {
    char chunk[256];
    while (!quit_) {
      pollfd fds[2] = {{port_.fd(), POLLIN, 0}, {wake_[0], POLLIN, 0}};
      const int ready = ::poll(fds, 2, kPollMs);
      if (ready < 0) {
        if (errno == EINTR) continue;
        return lost("polling the device failed");
      }
      if (fds[1].revents) return;
      if (fds[0].revents & POLLIN) {
        const ssize_t n = ::read(port_.fd(), chunk, sizeof chunk);
        if (n > 0) {
          take(std::string_view(chunk, static_cast<std::size_t>(n)));
          continue;
        }
        if (n == 0 || (errno != EAGAIN && errno != EINTR))
          return lost("the device hung up (unplugged?)");
      } else if (fds[0].revents & (POLLHUP | POLLERR | POLLNVAL)) {
        return lost("the device hung up (unplugged?)");
      }
    }
  }

  void lost(std::string reason) {
    std::lock_guard lock(mutex_);
    gone_ = config_.device + ": " + std::move(reason);
  }

  void take(std::string_view bytes) {
    const Steady::time_point now = Steady::now();
    std::lock_guard lock(mutex_);
    for (const char c : bytes) {
      if (c != '\n') {
        if (buffer_.size() < smart_cup::kMaxLineBytes + 1) buffer_.push_back(c);
        continue;
      }
      if (skipping_) {
        skipping_ = false;
      } else if (buffer_.size() > smart_cup::kMaxLineBytes) {
        ++counters_.overlong;
      } else if (auto pa = smart_cup::parse_pressure_line(buffer_, config_.chambers)) {
        ++counters_.lines;
        latest_ = Sample{std::move(*pa), now, counters_.lines};
        // Kept for drain(), bounded: a cycle that never drains loses the oldest.
        if (history_.size() >= kHistory) history_.pop_front();
        history_.push_back(*latest_);
      } else {
        ++counters_.rejected;
      }
      buffer_.clear();
    }
  }

  const SmartCupSerialConfig& config_;
  serial::SerialPort port_;
  int wake_[2] = {-1, -1};
  std::thread thread_;
  std::atomic<bool> quit_{false};

  mutable std::mutex mutex_;
  std::string buffer_;
  bool skipping_ = true;
  std::optional<Sample> latest_;
  std::deque<Sample> history_;
  std::optional<std::string> gone_;
  SerialLinkCounters counters_;
};

void validate(const SmartCupSerialConfig& c) {
  if (c.device.empty()) throw InvalidInput("device is required", "/device");
  serial::speed_of(c.baud);  // the termios speeds: a bad baud is a config error
  if (c.chambers < 1 || c.chambers > 16)
    throw InvalidInput("chambers must be 1 to 16", "/chambers");
  if (!(c.atmosphere_pa >= 50000.0 && c.atmosphere_pa <= 120000.0))
    throw InvalidInput("atmosphere_pa must be 50000 to 120000", "/atmosphere_pa");
  if (c.zero_samples < 1 || c.zero_samples > 10000)
    throw InvalidInput("zero_samples must be 1 to 10000", "/zero_samples");
  if (!(c.stale_after_s >= 0.001 && c.stale_after_s <= 10.0))
    throw InvalidInput("stale_after_s must be 0.001 to 10", "/stale_after_s");
  if (!(c.first_sample_timeout_s >= 0.01 && c.first_sample_timeout_s <= 60.0))
    throw InvalidInput("first_sample_timeout_s must be 0.01 to 60", "/first_sample_timeout_s");
  if (!(c.sample_rate_hz >= 1.0 && c.sample_rate_hz <= 100000.0))
    throw InvalidInput("sample_rate_hz must be 1 to 100000", "/sample_rate_hz");
}

SerialChamberSensor::SerialChamberSensor(SmartCupSerialConfig config, const CellClock& clock)
    : ChamberSensor("cup_sensor"), config_(std::move(config)), clock_(clock) {
  validate(config_);
}

SerialChamberSensor::~SerialChamberSensor() = default;

void SerialChamberSensor::on_configure() {
  link_.reset();
  link_ = std::make_unique<Link>(config_);
}

void SerialChamberSensor::on_activate() {
  link_->start();
  const Steady::time_point deadline =
      Steady::now() + std::chrono::duration_cast<Steady::duration>(
                          std::chrono::duration<double>(config_.first_sample_timeout_s));
  const std::size_t needed =
      config_.zero_on_activate ? std::max<std::size_t>(1, config_.zero_samples) : 1;
  std::vector<double> sum(config_.chambers, 0.0);
  std::size_t taken = 0;
  std::uint64_t last = 0;
  while (taken < needed) {
    if (auto gone = link_->gone()) throw IoError(*gone);
    if (Steady::now() > deadline) {
      link_->stop();
      const SerialLinkCounters c = link_->counters();
      throw IoError(config_.device + ": " + std::to_string(taken) + " of " +
                    std::to_string(needed) + " samples within " +
                    std::to_string(config_.first_sample_timeout_s) + " s of the start command (" +
                    std::to_string(c.rejected + c.overlong) + " lines rejected)");
    }
    if (auto s = link_->latest(); s && s->sequence != last) {
      last = s->sequence;
      for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += s->pressure_pa[k];
      ++taken;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  if (config_.zero_on_activate) {
    for (std::size_t k = 0; k < sum.size(); ++k) link_->atmosphere_[k] = sum[k] / double(taken);
  }
}

void SerialChamberSensor::on_deactivate() {
  if (link_) link_->stop();
}

ChamberReading SerialChamberSensor::read() {
  ChamberReading reading;
  reading.t_s = clock_.now_s();
  if (!active() || !link_) {
    reading.status = PortStatus::kNotActive;
    return reading;
  }
  if (auto gone = link_->gone()) {
    fail(*gone);
    reading.status = PortStatus::kFault;
    return reading;
  }
  const auto sample = link_->latest();
  const double age_s = sample ? seconds(Steady::now() - sample->at) : 1e9;
  if (!sample || age_s > config_.stale_after_s) {
    reading.status = PortStatus::kTimeout;
    return reading;
  }
  // Cell time of the sample: now, less how long ago it arrived.
  reading.t_s -= age_s;
  reading.vacuum_pa.resize(config_.chambers);
  for (std::size_t k = 0; k < config_.chambers; ++k)
    reading.vacuum_pa[k] = static_cast<float>(link_->atmosphere_[k] - sample->pressure_pa[k]);
  return reading;
}

bool SerialChamberSensor::drain(std::vector<ChamberReading>& out) {
  if (!active() || !link_) return true;
  const Steady::time_point now = Steady::now();
  const double now_s = clock_.now_s();
  for (const Link::Sample& s : link_->take_history()) {
    ChamberReading r;
    // Cell time of the sample: now, less how long ago it arrived (as read()).
    r.t_s = now_s - seconds(now - s.at);
    r.vacuum_pa.resize(config_.chambers);
    for (std::size_t k = 0; k < config_.chambers; ++k)
      r.vacuum_pa[k] = static_cast<float>(link_->atmosphere_[k] - s.pressure_pa[k]);
    out.push_back(std::move(r));
  }
  return true;
}

SerialLinkCounters SerialChamberSensor::counters() const {
  return link_ ? link_->counters() : SerialLinkCounters{};
}

std::vector<double> SerialChamberSensor::atmosphere_pa() const {
  return link_ ? link_->atmosphere_ : std::vector<double>(config_.chambers, config_.atmosphere_pa);
}

}  // namespace pickcell::drivers
