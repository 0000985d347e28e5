#pragma once
// Test fixture: a real Mosquitto broker on a free loopback port, in a
// directory of the test's, optionally with persistent sessions, more config
// lines (a password file) and a TLS listener. Stopped (and restartable on the
// same ports) by the test; never left running: the destructor ends it, and it
// dies with a crashed test (spawn's parent-death signal).

#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "child_process.hpp"

namespace pickcell::test {

/// A TLS listener's files (PEM), e.g. from make_test_certificates().
struct BrokerTls {
  std::filesystem::path ca, cert, key;
};

struct BrokerSettings {
  unsigned short port = 0;  ///< 0: a free one
  /// Sessions and their queued messages survive a restart: saved every
  /// second and at a clean stop (SIGTERM), not at a SIGKILL.
  bool persistent = false;
  std::string extra;             ///< more mosquitto.conf lines (a password file, ...)
  std::optional<BrokerTls> tls;  ///< also a TLS listener (tls_port(), tls_uri())
  bool start = true;             ///< start in the constructor
};

class MosquittoBroker {
 public:
  /// Writes the config into `dir` (created) and starts the broker.
  explicit MosquittoBroker(std::filesystem::path dir, unsigned short port = 0)
      : MosquittoBroker(std::move(dir), with_port(port)) {}
  MosquittoBroker(std::filesystem::path dir, BrokerSettings settings)
      : dir_(std::move(dir)), port_(settings.port ? settings.port : free_loopback_port()) {
    std::filesystem::create_directories(dir_);
    std::ofstream conf(dir_ / "mosquitto.conf");
    // Listener settings are per listener: each listener says them itself.
    conf << "per_listener_settings false\n"
         << "listener " << port_ << " 127.0.0.1\n";
    if (settings.tls) {
      tls_port_ = free_loopback_port();
      conf << "listener " << tls_port_ << " 127.0.0.1\n"
           << "cafile " << settings.tls->ca.string() << "\n"
           << "certfile " << settings.tls->cert.string() << "\n"
           << "keyfile " << settings.tls->key.string() << "\n";
    }
    if (settings.extra.find("allow_anonymous") == std::string::npos)
      conf << "allow_anonymous true\n";
    if (settings.persistent) {
      conf << "persistence true\nautosave_interval 1\npersistence_location "
           << (dir_.string() + "/") << "\n";
    } else {
      conf << "persistence false\n";
    }
    // A gone sink's share waits in its session: more than the default
    // 1000, and no cap on the bytes.
    conf << "max_queued_messages 1000000\n"
         << "max_inflight_messages 100\n"
         // Small QoS 1 messages: without it Nagle meets delayed ACKs (40 ms).
         << "set_tcp_nodelay true\n"
         << "log_type error\nlog_type warning\nlog_type notice\n"
         << "log_dest stderr\n"
         << settings.extra << "\n";
    // As root, mosquitto drops to the user `mosquitto` unless told not to.
    if (geteuid() == 0) conf << "user root\n";
    conf.close();
    if (settings.start) start();
  }
  ~MosquittoBroker() { stop(); }
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  /// Starts it (again) and waits until it accepts connections; throws with
  /// its log when it does not.
  void start() {
    if (pid_ > 0) return;
    pid_ = spawn({"/usr/sbin/mosquitto", "-c", (dir_ / "mosquitto.conf").string()},
                 dir_ / "mosquitto.log");
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!accepts(port_) || (tls_port_ && !accepts(tls_port_))) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("mosquitto exited: " + read_text(dir_ / "mosquitto.log"));
      }
      if (std::chrono::steady_clock::now() > end) {
        stop();
        throw std::runtime_error("mosquitto did not listen on " + std::to_string(port_));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  /// SIGTERM, as an operator would; a persistent broker saves its sessions.
  void stop() {
    terminate(pid_);
    pid_ = -1;
  }
  /// SIGKILL: the broker dies mid-flight (what it had not saved is gone).
  void kill_now() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  bool running() const { return pid_ > 0; }

  unsigned short port() const { return port_; }
  std::string uri() const { return "tcp://127.0.0.1:" + std::to_string(port_); }
  unsigned short tls_port() const { return tls_port_; }
  /// ssl://127.0.0.1:<tls port> (the test certificate names 127.0.0.1 and localhost).
  std::string tls_uri() const { return "ssl://127.0.0.1:" + std::to_string(tls_port_); }
  const std::filesystem::path& dir() const { return dir_; }
  std::string log() const { return read_text(dir_ / "mosquitto.log"); }

 private:
  static BrokerSettings with_port(unsigned short port) {
    BrokerSettings s;
    s.port = port;
    return s;
  }

  std::filesystem::path dir_;
  unsigned short port_;
  unsigned short tls_port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace pickcell::test
