#pragma once
// The fan-out of stream frames to WebSocket clients (after Beast's chat-multi
// example): the list of clients is copied under the lock, and every send
// happens outside it, on the client's own strand.

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_set>
#include <vector>

namespace pickcell::server {

class WebsocketSession;

/// A frame for every client subscribed to its topic.
struct StreamFrame {
  std::string topic;
  std::shared_ptr<const std::string> text;
};

class StreamHub {
 public:
  void join(WebsocketSession* session);
  void leave(WebsocketSession* session);
  /// Queues the frame on each subscribed client; never waits for one.
  void publish(const StreamFrame& frame);
  /// Closes every client (shutdown).
  void close_all();
  std::size_t clients() const;
  /// Frames clients lost because they read too slowly, over all clients.
  std::size_t frames_dropped() const { return dropped_.load(); }
  void count_dropped(std::size_t n) { dropped_ += n; }

 private:
  std::vector<std::weak_ptr<WebsocketSession>> snapshot() const;
  mutable std::mutex mutex_;
  std::unordered_set<WebsocketSession*> sessions_;
  std::atomic<std::size_t> dropped_{0};
};

}  // namespace pickcell::server
