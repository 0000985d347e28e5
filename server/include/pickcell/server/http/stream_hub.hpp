#pragma once
// The fan-out of stream frames to WebSocket clients (after Beast's chat-multi
// example): the list of clients is copied under the lock, and every send
// happens outside it, on the client's own strand.
// A client's credential is checked again every few hundred milliseconds
// (start_rechecks): one locked, removed, revoked, logged out or expired since
// the handshake closes its streams with a policy-violation close frame.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "pickcell/server/auth/rights.hpp"

namespace pickcell::server {

class WebsocketSession;

/// A frame for every client subscribed to its topic.
struct StreamFrame {
  std::string topic;
  std::shared_ptr<const std::string> text;
};

class StreamHub {
 public:
  /// Why a principal's credential no longer holds, or nothing while it does.
  using CredentialCheck = std::function<std::optional<std::string>(const Principal&)>;

  StreamHub();
  ~StreamHub();
  void join(WebsocketSession* session);
  void leave(WebsocketSession* session);
  /// Queues the frame on each subscribed client; never waits for one.
  void publish(const StreamFrame& frame);
  /// Closes every client (shutdown).
  void close_all();
  /// Checks each client's credential once (a credential shared by several
  /// clients once for all) and closes, with the reason, those that fail.
  void recheck(const CredentialCheck& why_not);
  /// Runs recheck every `period` on `io` until stop_rechecks().
  void start_rechecks(boost::asio::io_context& io, std::chrono::milliseconds period,
                      CredentialCheck why_not);
  /// Any thread; the timer is cancelled on its own context.
  void stop_rechecks();
  std::size_t clients() const;
  /// Frames clients lost because they read too slowly, over all clients.
  std::size_t frames_dropped() const { return dropped_.load(); }
  void count_dropped(std::size_t n) { dropped_ += n; }

 private:
  struct Rechecks;
  void arm_recheck();
  std::vector<std::weak_ptr<WebsocketSession>> snapshot() const;
  mutable std::mutex mutex_;
  std::unordered_set<WebsocketSession*> sessions_;
  std::atomic<std::size_t> dropped_{0};
  std::shared_ptr<Rechecks> rechecks_;
};

}  // namespace pickcell::server
