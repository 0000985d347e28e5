#pragma once
// Test helper: a QoS 1 subscriber to pickcell/# that keeps every message; a
// persistent session (clean_session false) when the broker keeps sessions
// across a restart.

#include <mqtt/async_client.h>

#include <chrono>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace pickcell::test {

class Subscriber {
 public:
  explicit Subscriber(const std::string& uri, bool persistent = false)
      : client_(uri, "test-subscriber") {
    client_.set_message_callback([this](mqtt::const_message_ptr m) {
      std::lock_guard lock(mutex_);
      messages_.emplace_back(m->get_topic(), m->to_string());
    });
    client_.set_connected_handler([this](const std::string&) {
      // A fresh session needs its subscription again; a kept one has it.
      client_.subscribe("pickcell/#", 1);
    });
    mqtt::connect_options o;
    o.set_clean_session(!persistent);
    o.set_automatic_reconnect(std::chrono::milliseconds(100), std::chrono::milliseconds(500));
    client_.connect(o)->wait();
  }
  ~Subscriber() {
    try {
      if (client_.is_connected()) client_.disconnect()->wait_for(std::chrono::seconds(2));
    } catch (...) {
    }
  }
  std::vector<std::pair<std::string, std::string>> messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  /// The messages on topics that begin with `prefix`.
  std::vector<std::pair<std::string, std::string>> on(const std::string& prefix) const {
    std::vector<std::pair<std::string, std::string>> out;
    for (auto& m : messages())
      if (m.first.rfind(prefix, 0) == 0) out.push_back(m);
    return out;
  }

 private:
  mqtt::async_client client_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, std::string>> messages_;
};

}  // namespace pickcell::test
