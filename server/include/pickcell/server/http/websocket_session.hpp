#pragma once
// One WebSocket client of /api/v1/stream. It sends {"subscribe": [topics]};
// the server sends JSON frames, each with a "topic". The write queue is
// bounded: when it is full the oldest unsent frame goes, and the client is
// told how many it lost with a {"topic": "lost", "frames": N} frame.
//
// This base is the protocol, and what StreamHub holds; WebsocketSessionOn
// (plain or TLS) owns the WebSocket stream and does its I/O.

#include <boost/asio/any_io_executor.hpp>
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
  virtual ~WebsocketSession();
  /// Accepts the upgrade request and starts reading.
  virtual void run(Request request) = 0;
  /// Queues a frame if the client subscribed to its topic (any thread).
  void send(const std::string& topic, std::shared_ptr<const std::string> frame);
  /// Closes the connection (any thread).
  void close();
  /// Closes the connection with code 1008 (policy violation) and the reason (any
  /// thread; posted to the strand).
  void close(std::string reason);
  /// Who opened the stream.
  const Principal& principal() const { return principal_; }

 protected:
  /// `slot` is held for the connection's life (the server's connection caps).
  WebsocketSession(StreamHub& hub, const ServerLimits& limits, Principal principal,
                   std::shared_ptr<void> slot);

  void on_accept(boost::beast::error_code ec);
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void on_send(const std::string& topic, std::shared_ptr<const std::string> frame);
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void reply(const std::string& text);
  void begin_close(boost::beast::websocket::close_reason reason);

  // The stream's part.
  /// The connection's strand.
  virtual boost::asio::any_io_executor executor() = 0;
  /// Reads one message into buffer_, then calls on_read.
  virtual void do_read() = 0;
  /// Writes queue_.front() as text, then calls on_write.
  virtual void do_write() = 0;
  /// Sends the close frame with close_reason_ (once the queue is written).
  virtual void do_close() = 0;

  boost::beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  boost::beast::websocket::close_reason close_reason_{
      boost::beast::websocket::close_code::going_away};

 private:
  StreamHub& hub_;
  std::size_t queue_limit_;
  Principal principal_;
  std::set<std::string> topics_;
  std::size_t lost_ = 0;
  bool joined_ = false;
  bool closing_ = false;
  std::shared_ptr<void> slot_;
};

}  // namespace pickcell::server
