#include "pickcell/drivers/ur/rtde_client.hpp"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "rtde_protocol.hpp"
#include "tcp_link.hpp"

namespace pickcell::drivers::ur {
namespace {

using Clock = std::chrono::steady_clock;
using rtde::VarType;

struct OutputVar {
  const char* name;
  VarType type;
};
// The recipe's order is the order of the values in every data package.
constexpr std::array<OutputVar, 15> kOutputs{{
    {"actual_TCP_pose", VarType::kVector6d},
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
    {"output_int_register_24", VarType::kInt32},
    {"output_int_register_25", VarType::kInt32},
}};

constexpr int kFirstRegister = 24;  // 0..23 belong to fieldbuses and PolyScope's own use
constexpr int kMaxRegisters = 24;   // 24..47

const std::vector<std::pair<std::string, VarType>> kOutputRecipeNames = [] {
  std::vector<std::pair<std::string, VarType>> v;
  for (const OutputVar& o : kOutputs) v.emplace_back(o.name, o.type);
  return v;
}();

UrState state_from(const std::vector<rtde::Value>& v) {
  UrState s;
  s.actual_tcp_pose = std::get<std::array<double, 6>>(v[0]);
  s.actual_q = std::get<std::array<double, 6>>(v[1]);
  s.actual_tcp_force = std::get<std::array<double, 6>>(v[2]);
  s.runtime_state = std::get<std::uint32_t>(v[3]);
  s.robot_mode = std::get<std::int32_t>(v[4]);
  s.safety_mode = std::get<std::int32_t>(v[5]);
  s.safety_status_bits = std::get<std::uint32_t>(v[6]);
  s.robot_status_bits = std::get<std::uint32_t>(v[7]);
  s.digital_input_bits = std::get<std::uint64_t>(v[8]);
  s.digital_output_bits = std::get<std::uint64_t>(v[9]);
  s.standard_analog_input0 = std::get<double>(v[10]);
  s.standard_analog_input1 = std::get<double>(v[11]);
  s.tool_analog_input0 = std::get<double>(v[12]);
  s.progress_register = std::get<std::int32_t>(v[13]);
  s.phase_register = std::get<std::int32_t>(v[14]);
  return s;
}

std::string type_list(const std::vector<std::string>& types) { return rtde::join_list(types); }

}  // namespace

void validate(const RtdeConfig& c) {
  if (c.host.empty()) throw InvalidInput("the robot's host is empty", "/host");
  if (c.port < 1 || c.port > 65535) throw InvalidInput("rtde_port must be 1..65535", "/rtde_port");
  if (!(c.frequency_hz > 0.0 && c.frequency_hz <= 500.0))
    throw InvalidInput("frequency_hz must be in (0, 500]", "/frequency_hz");
  if (c.int_registers < 0 || c.int_registers > kMaxRegisters)
    throw InvalidInput("int_registers must be 0..24", "/int_registers");
  if (c.double_registers < 0 || c.double_registers > kMaxRegisters)
    throw InvalidInput("double_registers must be 0..24", "/double_registers");
  if (c.int_registers + c.double_registers == 0)
    throw InvalidInput("the command recipe needs at least one register", "/int_registers");
  if (!(c.connect_timeout_s > 0.0 && c.connect_timeout_s <= 60.0))
    throw InvalidInput("connect_timeout_s must be in (0, 60]", "/connect_timeout_s");
  if (!(c.reply_timeout_s > 0.0 && c.reply_timeout_s <= 60.0))
    throw InvalidInput("reply_timeout_s must be in (0, 60]", "/reply_timeout_s");
  if (c.queue_capacity < 1 || c.queue_capacity > 1'000'000)
    throw InvalidInput("queue_capacity must be 1..1000000", "/queue_capacity");
  if (!(c.stale_after_s >= 2.0 / c.frequency_hz && c.stale_after_s <= 60.0))
    throw InvalidInput("stale_after_s must be at least two periods and at most 60 s",
                       "/stale_after_s");
}

const std::vector<std::string>& rtde_output_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const OutputVar& o : kOutputs) v.emplace_back(o.name);
    return v;
  }();
  return names;
}

/// Every consumer's queue and callback. The queues and the callbacks have a
/// lock each: remove() waits out a running callback, while drain() never waits
/// for one.
class RtdeClient::Fanout {
 public:
  explicit Fanout(std::size_t capacity) : capacity_(capacity) { queues_[kDefaultConsumer]; }

  ConsumerId add(std::function<void(const UrState&)> on_package) {
    std::scoped_lock lock(callback_mutex_, queue_mutex_);
    const ConsumerId id = next_id_++;
    queues_[id];
    if (on_package) callbacks_[id] = std::move(on_package);
    return id;
  }

  void remove(ConsumerId id) {
    if (id == kDefaultConsumer) return;
    std::scoped_lock lock(callback_mutex_, queue_mutex_);
    callbacks_.erase(id);
    queues_.erase(id);
  }

  /// The reader thread's: queue `s` for every consumer, then run the callbacks.
  void publish(const UrState& s) {
    {
      std::lock_guard lock(queue_mutex_);
      for (auto& [id, q] : queues_) {
        if (q.states.size() >= capacity_) {
          q.states.pop_front();
          ++q.dropped;
        }
        q.states.push_back(s);
      }
    }
    std::lock_guard lock(callback_mutex_);
    for (auto& [id, callback] : callbacks_) callback(s);
  }

  std::size_t drain(ConsumerId id, std::vector<UrState>& out) {
    std::lock_guard lock(queue_mutex_);
    const auto it = queues_.find(id);
    if (it == queues_.end()) return 0;
    const std::size_t n = it->second.states.size();
    out.insert(out.end(), it->second.states.begin(), it->second.states.end());
    it->second.states.clear();
    return n;
  }

  std::uint64_t dropped(ConsumerId id) const {
    std::lock_guard lock(queue_mutex_);
    const auto it = queues_.find(id);
    return it == queues_.end() ? 0 : it->second.dropped;
  }

 private:
  struct Queue {
    std::deque<UrState> states;
    std::uint64_t dropped = 0;
  };
  const std::size_t capacity_;
  std::mutex callback_mutex_;  // taken before queue_mutex_ where both are
  mutable std::mutex queue_mutex_;
  std::map<ConsumerId, Queue> queues_;
  std::map<ConsumerId, std::function<void(const UrState&)>> callbacks_;
  ConsumerId next_id_ = kDefaultConsumer + 1;
};

/// The connection: the handshake on the caller's thread, then the reader.
class RtdeClient::Link {
 public:
  Link(const RtdeConfig& config, Fanout& fanout) : config_(config), fanout_(fanout) {}
  ~Link() { close(); }

  void handshake() {
    tcp_.connect(config_.host, config_.port, config_.connect_timeout_s);
    send(rtde::encode_request_protocol_version(rtde::kProtocolVersion));
    const auto accepted = rtde::decode_accepted(await(rtde::PackageType::kRequestProtocolVersion));
    if (!accepted) throw IoError("malformed reply to the RTDE protocol version request");
    if (!*accepted)
      throw IoError(
          "the controller refused RTDE protocol version 2 (a controller older than "
          "CB3 3.5 speaks only version 1, which pickcell does not)");

    send(rtde::encode_get_urcontrol_version_request());
    const auto v = rtde::decode_controller_version(await(rtde::PackageType::kGetUrcontrolVersion));
    if (!v) throw IoError("malformed URControl version reply");
    version_ = {v->major, v->minor, v->bugfix, v->build};
    // CB3 controllers (major version 3) stream at most 125 Hz.
    if (version_.major < 5 && config_.frequency_hz > 125.0)
      throw InvalidInput("a CB3 controller (URControl " + std::to_string(version_.major) + "." +
                             std::to_string(version_.minor) +
                             ") streams at most 125 Hz; frequency_hz is " +
                             std::to_string(config_.frequency_hz),
                         "/frequency_hz");

    send(rtde::encode_setup_outputs({config_.frequency_hz, rtde_output_names()}));
    output_recipe_ = setup_reply(rtde::PackageType::kSetupOutputs, "output", kOutputRecipeNames);
    for (const auto& [name, type] : kOutputRecipeNames) output_types_.push_back(type);

    std::vector<std::pair<std::string, VarType>> commands;
    for (int i = 0; i < config_.int_registers; ++i)
      commands.emplace_back("input_int_register_" + std::to_string(kFirstRegister + i),
                            VarType::kInt32);
    for (int i = 0; i < config_.double_registers; ++i)
      commands.emplace_back("input_double_register_" + std::to_string(kFirstRegister + i),
                            VarType::kDouble);
    send(rtde::encode_setup_inputs(names_of(commands)));
    command_recipe_ = setup_reply(rtde::PackageType::kSetupInputs, "input", commands);
    ints_.assign(static_cast<std::size_t>(config_.int_registers), 0);
    doubles_.assign(static_cast<std::size_t>(config_.double_registers), 0.0);

    const std::vector<std::pair<std::string, VarType>> outputs{
        {"standard_digital_output_mask", VarType::kUint8},
        {"standard_digital_output", VarType::kUint8},
        {"configurable_digital_output_mask", VarType::kUint8},
        {"configurable_digital_output", VarType::kUint8}};
    send(rtde::encode_setup_inputs(names_of(outputs)));
    output_bits_recipe_ = setup_reply(rtde::PackageType::kSetupInputs, "input", outputs);
  }

  void start() {
    // After a pause the reader thread owns the socket: it takes the reply.
    if (reader_.joinable()) {
      if (lost_) throw IoError(lost_reason());
      std::unique_lock lock(mutex_);
      start_reply_.reset();
      lock.unlock();
      send(rtde::encode_empty(rtde::PackageType::kStart));
      lock.lock();
      if (!cv_.wait_for(lock, std::chrono::duration<double>(config_.reply_timeout_s),
                        [this] { return start_reply_.has_value() || lost_.load(); }))
        throw IoError("no reply to the RTDE start request");
      if (lost_) throw IoError(lost_reason_);
      if (!*start_reply_) throw IoError("the controller refused to start the RTDE stream");
      streaming_ = true;
      return;
    }
    send(rtde::encode_empty(rtde::PackageType::kStart));
    const auto accepted = rtde::decode_accepted(await(rtde::PackageType::kStart));
    if (!accepted) throw IoError("malformed reply to the RTDE start request");
    if (!*accepted) throw IoError("the controller refused to start the RTDE stream");
    streaming_ = true;
    started_at_ = Clock::now();
    reader_ = std::thread([this] { read_loop(); });
  }

  PortStatus pause() {
    if (lost_ || !streaming_) return PortStatus::kNotActive;
    std::unique_lock lock(mutex_);
    pause_reply_.reset();
    lock.unlock();
    if (!try_send(rtde::encode_empty(rtde::PackageType::kPause))) return PortStatus::kFault;
    lock.lock();
    if (!cv_.wait_for(lock, std::chrono::duration<double>(config_.reply_timeout_s),
                      [this] { return pause_reply_.has_value() || lost_.load(); }))
      return PortStatus::kTimeout;
    if (lost_ || !*pause_reply_) return PortStatus::kFault;
    streaming_ = false;
    return PortStatus::kOk;
  }

  void close() {
    quit_ = true;
    tcp_.shutdown();
    if (reader_.joinable()) reader_.join();
    tcp_.close();
  }

  PortStatus write_registers(const std::vector<std::int32_t>& ints,
                             const std::vector<double>& doubles) {
    if (lost_ || !streaming_) return PortStatus::kNotActive;
    {
      std::lock_guard lock(write_mutex_);
      for (std::size_t i = 0; i < ints.size() && i < ints_.size(); ++i) ints_[i] = ints[i];
      for (std::size_t i = 0; i < doubles.size() && i < doubles_.size(); ++i)
        doubles_[i] = doubles[i];
    }
    commanded_ = true;
    return try_send(command_package()) ? PortStatus::kOk : PortStatus::kFault;
  }

  /// The command recipe's package from the register image.
  rtde::Bytes command_package() {
    rtde::DataPackage d;
    d.recipe_id = command_recipe_;
    std::lock_guard lock(write_mutex_);
    for (std::int32_t v : ints_) d.values.emplace_back(v);
    for (double v : doubles_) d.values.emplace_back(v);
    return rtde::encode_data_package(d);
  }

  PortStatus write_digital_outputs(const UrDigitalOutputs& o) {
    if (lost_ || !streaming_) return PortStatus::kNotActive;
    rtde::DataPackage d;
    d.recipe_id = output_bits_recipe_;
    d.values = {rtde::Value{o.standard_mask}, rtde::Value{o.standard},
                rtde::Value{o.configurable_mask}, rtde::Value{o.configurable}};
    return try_send(rtde::encode_data_package(d)) ? PortStatus::kOk : PortStatus::kFault;
  }

  UrControllerVersion version() const { return version_; }
  std::optional<UrState> latest() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  std::uint64_t received() const { return received_; }
  bool lost() const { return lost_; }
  std::string lost_reason() const {
    std::lock_guard lock(mutex_);
    return lost_reason_;
  }
  std::string text() const {
    std::lock_guard lock(mutex_);
    return text_;
  }

 private:
  static std::vector<std::string> names_of(const std::vector<std::pair<std::string, VarType>>& v) {
    std::vector<std::string> names;
    for (const auto& [name, type] : v) names.push_back(name);
    return names;
  }

  void send(const rtde::Bytes& bytes) {
    std::lock_guard lock(write_mutex_);
    tcp_.send_all(bytes.data(), bytes.size(), config_.reply_timeout_s);
  }

  /// For the cyclic writes: a failure marks the link lost instead of throwing.
  bool try_send(const rtde::Bytes& bytes) {
    try {
      send(bytes);
      return true;
    } catch (const IoError& e) {
      mark_lost(std::string("cannot write to the controller: ") + e.what());
      return false;
    }
  }

  /// Reads until a package of `type` arrives (text messages on the way are
  /// kept; stray data packages skipped). Throws IoError on timeout or garbage.
  rtde::Bytes await(rtde::PackageType type) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(config_.reply_timeout_s);
    const char want = static_cast<char>(type);
    while (true) {
      rtde::Package p;
      const rtde::DecodeStatus s = decoder_.next(p);
      if (s == rtde::DecodeStatus::kPackage) {
        if (p.type == type) return std::move(p.payload);
        if (p.type == rtde::PackageType::kTextMessage) keep_text(p.payload);
        continue;
      }
      if (s != rtde::DecodeStatus::kNeedMore)
        throw IoError(
            std::string("garbage from the controller while waiting for '") + want + "' (" +
            (s == rtde::DecodeStatus::kBadSize ? "bad package size" : "unknown package type") +
            ")");
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (left <= 0.0)
        throw IoError(std::string("no '") + want + "' reply from the controller within " +
                      std::to_string(config_.reply_timeout_s) + " s");
      std::size_t got = 0;
      switch (tcp_.receive(buffer_.data(), buffer_.size(), left, got)) {
        case TcpLink::Receive::kData:
          decoder_.feed(buffer_.data(), got);
          break;
        case TcpLink::Receive::kTimeout:
          break;
        case TcpLink::Receive::kClosed:
          throw IoError(std::string("the controller closed the connection while pickcell waited "
                                    "for '") +
                        want + "'");
        case TcpLink::Receive::kError:
          throw IoError("reading from the controller failed: " + tcp_.error());
      }
    }
  }

  /// Checks a setup reply against what was asked; returns the recipe id.
  std::uint8_t setup_reply(rtde::PackageType type, const char* kind,
                           const std::vector<std::pair<std::string, VarType>>& asked) {
    const auto reply = rtde::decode_setup_reply(await(type));
    if (!reply) throw IoError(std::string("malformed RTDE ") + kind + " setup reply");
    if (reply->types.size() != asked.size())
      throw IoError("the controller answered " + std::to_string(reply->types.size()) +
                    " types for " + std::to_string(asked.size()) + " RTDE " + kind + "s (" +
                    type_list(reply->types) + ")");
    for (std::size_t i = 0; i < asked.size(); ++i) {
      const std::string& name = asked[i].first;
      const std::string& got = reply->types[i];
      if (got == rtde::kNotFound)
        throw InvalidInput("RTDE " + std::string(kind) + " '" + name +
                           "' is not known to this controller (NOT_FOUND); its URControl " +
                           std::to_string(version_.major) + "." + std::to_string(version_.minor) +
                           " may be too old");
      if (got == rtde::kInUse)
        throw IoError("RTDE " + std::string(kind) + " '" + name +
                      "' is in use by another RTDE client or a fieldbus (IN_USE)");
      const auto t = rtde::parse_var_type(got);
      if (!t || *t != asked[i].second)
        throw IoError("RTDE " + std::string(kind) + " '" + name + "' has type '" + got +
                      "', pickcell expects " + std::string(rtde::to_string(asked[i].second)));
    }
    if (reply->recipe_id == 0)
      throw IoError(std::string("the controller refused the RTDE ") + kind + " recipe");
    return reply->recipe_id;
  }

  void keep_text(const rtde::Bytes& payload) {
    const auto m = rtde::decode_text_message(payload);
    if (!m) return;
    std::lock_guard lock(mutex_);
    text_ = m->source.empty() ? m->message : m->source + ": " + m->message;
  }

  void mark_lost(std::string reason) {
    std::lock_guard lock(mutex_);
    if (lost_) return;
    lost_reason_ = std::move(reason);
    lost_ = true;
    cv_.notify_all();
  }

  void read_loop() {
    Clock::time_point last = started_at_;
    while (!quit_ && !lost_) {
      rtde::Package p;
      rtde::DecodeStatus s;
      while ((s = decoder_.next(p)) == rtde::DecodeStatus::kPackage) {
        if (!handle(p)) return;
        if (p.type == rtde::PackageType::kDataPackage) last = Clock::now();
      }
      // Once per received batch, the last command again: the control script's
      // watchdog sees pickcell alive exactly as long as this thread runs.
      if (feed_now_ && config_.feed_watchdog && commanded_) {
        feed_now_ = false;
        if (!try_send(command_package())) return;
      }
      if (s != rtde::DecodeStatus::kNeedMore) {
        mark_lost(s == rtde::DecodeStatus::kBadSize
                      ? "the RTDE stream is out of step (a package size out of range)"
                      : "the RTDE stream is out of step (an unknown package type)");
        return;
      }
      std::size_t got = 0;
      switch (tcp_.receive(buffer_.data(), buffer_.size(), 0.02, got)) {
        case TcpLink::Receive::kData:
          decoder_.feed(buffer_.data(), got);
          break;
        case TcpLink::Receive::kTimeout:
          break;
        case TcpLink::Receive::kClosed:
          if (!quit_) mark_lost("the controller closed the RTDE connection");
          return;
        case TcpLink::Receive::kError:
          if (!quit_) mark_lost("reading from the controller failed: " + tcp_.error());
          return;
      }
      if (streaming_) {
        const double quiet_s = std::chrono::duration<double>(Clock::now() - last).count();
        if (quiet_s > config_.stale_after_s) {
          mark_lost("no RTDE data package for " + std::to_string(quiet_s) + " s");
          return;
        }
      } else {
        last = Clock::now();
      }
    }
  }

  /// One package while streaming; false when the link is now lost.
  bool handle(const rtde::Package& p) {
    const Clock::time_point now = Clock::now();
    switch (p.type) {
      case rtde::PackageType::kDataPackage: {
        const auto d = rtde::decode_data_package(p.payload, output_types_);
        if (!d || d->recipe_id != output_recipe_) {
          mark_lost("a data package that does not match the output recipe");
          return false;
        }
        UrState s = state_from(d->values);
        s.arrival = now;
        {
          std::lock_guard lock(mutex_);
          s.sequence = received_;
          latest_ = s;
          ++received_;
        }
        fanout_.publish(s);
        feed_now_ = true;
        return true;
      }
      case rtde::PackageType::kPause: {
        const auto accepted = rtde::decode_accepted(p.payload);
        std::lock_guard lock(mutex_);
        pause_reply_ = accepted.value_or(false);
        cv_.notify_all();
        return true;
      }
      case rtde::PackageType::kStart: {
        const auto accepted = rtde::decode_accepted(p.payload);
        std::lock_guard lock(mutex_);
        start_reply_ = accepted.value_or(false);
        cv_.notify_all();
        return true;
      }
      case rtde::PackageType::kTextMessage:
        keep_text(p.payload);
        return true;
      default:
        return true;  // replies nobody waits for
    }
  }

  const RtdeConfig& config_;
  Fanout& fanout_;
  TcpLink tcp_;
  rtde::PackageDecoder decoder_;
  std::array<std::uint8_t, 4096> buffer_{};
  UrControllerVersion version_;
  std::uint8_t output_recipe_ = 0;
  std::uint8_t command_recipe_ = 0;
  std::uint8_t output_bits_recipe_ = 0;
  std::vector<VarType> output_types_;
  std::mutex write_mutex_;  // one writer at a time on the socket, and the register image
  std::vector<std::int32_t> ints_;
  std::vector<double> doubles_;
  std::thread reader_;
  std::atomic<bool> quit_{false};
  std::atomic<bool> streaming_{false};
  std::atomic<bool> lost_{false};
  std::atomic<bool> commanded_{false};  // write_registers() called: there is an image to feed
  bool feed_now_ = false;               // the reader thread's own
  Clock::time_point started_at_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<UrState> latest_;
  std::atomic<std::uint64_t> received_{0};
  std::optional<bool> pause_reply_;
  std::optional<bool> start_reply_;
  std::string lost_reason_;
  std::string text_;
};

RtdeClient::RtdeClient(RtdeConfig config) : config_(std::move(config)) {
  validate(config_);
  fanout_ = std::make_unique<Fanout>(config_.queue_capacity);
}

RtdeClient::~RtdeClient() { disconnect(); }

// link_ is swapped under an exclusive lock and used under a shared one, so a
// vacuum's timer thread may write while the arm reconnects. A link is
// destroyed (its reader joined) outside the lock, so a reader thread's
// callback that calls the client cannot deadlock against disconnect().

void RtdeClient::connect() {
  {
    std::shared_lock lock(link_mutex_);
    if (link_ && !link_->lost()) throw StateError("the RTDE client is already connected");
  }
  disconnect();
  auto link = std::make_unique<Link>(config_, *fanout_);
  link->handshake();  // throws; the half-open link closes with `link`
  std::unique_lock lock(link_mutex_);
  link_.swap(link);
  lock.unlock();
  // `link` holds what another connect() may have put there meanwhile; it goes here.
}

void RtdeClient::start() {
  std::shared_lock lock(link_mutex_);
  if (!link_) throw StateError("the RTDE client is not connected");
  link_->start();
}

PortStatus RtdeClient::pause() {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->pause() : PortStatus::kNotActive;
}

void RtdeClient::disconnect() {
  std::unique_ptr<Link> gone;
  {
    std::unique_lock lock(link_mutex_);
    gone.swap(link_);
  }
  gone.reset();
}

bool RtdeClient::connected() const {
  std::shared_lock lock(link_mutex_);
  return link_ && !link_->lost();
}

UrControllerVersion RtdeClient::controller_version() const {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->version() : UrControllerVersion{};
}

std::optional<UrState> RtdeClient::latest() const {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->latest() : std::nullopt;
}

std::uint64_t RtdeClient::packages_received() const {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->received() : 0;
}

std::size_t RtdeClient::drain(std::vector<UrState>& out) {
  return fanout_->drain(kDefaultConsumer, out);
}

std::uint64_t RtdeClient::packages_dropped() const { return fanout_->dropped(kDefaultConsumer); }

RtdeClient::ConsumerId RtdeClient::add_consumer(std::function<void(const UrState&)> on_package) {
  return fanout_->add(std::move(on_package));
}

void RtdeClient::remove_consumer(ConsumerId id) { fanout_->remove(id); }

std::size_t RtdeClient::drain(ConsumerId id, std::vector<UrState>& out) {
  return fanout_->drain(id, out);
}

std::uint64_t RtdeClient::packages_dropped(ConsumerId id) const { return fanout_->dropped(id); }

bool RtdeClient::lost() const {
  std::shared_lock lock(link_mutex_);
  return link_ && link_->lost();
}

std::string RtdeClient::lost_reason() const {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->lost_reason() : std::string{};
}

std::string RtdeClient::last_text_message() const {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->text() : std::string{};
}

PortStatus RtdeClient::write_registers(const std::vector<std::int32_t>& ints,
                                       const std::vector<double>& doubles) {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->write_registers(ints, doubles) : PortStatus::kNotActive;
}

PortStatus RtdeClient::write_digital_outputs(const UrDigitalOutputs& outputs) {
  std::shared_lock lock(link_mutex_);
  return link_ ? link_->write_digital_outputs(outputs) : PortStatus::kNotActive;
}

}  // namespace pickcell::drivers::ur
