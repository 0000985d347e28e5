#pragma once
// One WebSocket client of /api/v1/stream. It sends {"subscribe": [topics]};
// the server sends JSON frames, each with a "topic". The write queue is
// bounded: when it is full the oldest unsent frame goes, and the client is
// told how many it lost with a {"topic": "lost", "frames": N} frame.

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <set>
#include <string>

#include "pickcell/server/auth/rights.hpp"
#include "pickcell/server/http/http_types.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

class StreamHub;

class WebsocketSession : public std::enable_shared_from_this<WebsocketSession> {
 public:
  /// `slot` is held for the connection's life (the server's connection cap).
  WebsocketSession(boost::asio::ip::tcp::socket&& socket, StreamHub& hub,
                   const ServerLimits& limits, Principal principal, std::shared_ptr<void> slot);
  ~WebsocketSession();
  /// Accepts the upgrade request and starts reading.
  void run(Request request);
  /// Queues a frame if the client subscribed to its topic (any thread).
  void send(const std::string& topic, std::shared_ptr<const std::string> frame);
  /// Closes the connection (any thread).
  void close();
  /// Closes it with policy_error (1008) and `reason` (at most 123 bytes): its
  /// credential no longer holds. Queued frames are dropped (any thread).
  void close(std::string reason);
  /// Who opened the stream; fixed at the handshake (any thread).
  const Principal& principal() const { return principal_; }

 private:
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void on_send(const std::string& topic, std::shared_ptr<const std::string> frame);
  void do_write();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void reply(const std::string& text);
  void do_close();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  StreamHub& hub_;
  std::size_t queue_limit_;
  Principal principal_;
  std::set<std::string> topics_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::size_t lost_ = 0;
  bool joined_ = false;
  bool closing_ = false;
  boost::beast::websocket::close_reason close_reason_{
      boost::beast::websocket::close_code::going_away};
  std::shared_ptr<void> slot_;
};

/// The topics a client may subscribe to.
const std::set<std::string>& stream_topics();

}  // namespace pickcell::server
