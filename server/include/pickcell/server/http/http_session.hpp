#pragma once
// One HTTP/1.1 connection (after Beast's advanced_server_flex): keep-alive,
// one request at a time on the connection's strand, header and body limits,
// and the upgrade of /api/v1/stream to a WebSocket. Deadlines, against
// slow-loris and idle sockets: the request line and headers must arrive
// within the first-byte timeout (on a new connection) or the keep-alive
// timeout (after an answer), and the whole request within the read timeout.
//
// This base is the protocol; PlainHttpSession and SslHttpSession own the
// stream and do its I/O.

#include <boost/beast/core.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "pickcell/server/auth/rights.hpp"
#include "pickcell/server/http/http_types.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

class RequestDispatcher;
class StreamHub;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  virtual ~HttpSession() = default;
  /// Starts the session on its strand (a TLS one shakes hands first).
  virtual void run() = 0;

 protected:
  /// `slot` is held for the connection's life (the server's connection caps).
  HttpSession(RequestDispatcher& dispatcher, StreamHub& hub, const ServerLimits& limits,
              std::shared_ptr<void> slot, std::string remote);
  static std::string remote_of(const boost::asio::ip::tcp::socket& socket);

  void do_read();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void send(Response response);
  void on_write(bool keep_alive, boost::beast::error_code ec, std::size_t bytes);

  // The stream's part.
  virtual boost::beast::tcp_stream& tcp() = 0;
  /// Reads the request line and headers into parser_, then calls on_header.
  virtual void read_header() = 0;
  /// Reads the rest of the request into parser_, then calls on_read.
  virtual void read_body() = 0;
  /// Writes *pending_, then calls on_write.
  virtual void write(bool keep_alive) = 0;
  /// Ends the connection (lingering: the client's last bytes are drained).
  virtual void close() = 0;
  /// Hands the stream to a WebSocket session, with the request in parser_.
  virtual void upgrade(Principal principal) = 0;

  boost::beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  RequestDispatcher& dispatcher_;
  StreamHub& hub_;
  const ServerLimits& limits_;
  std::shared_ptr<void> slot_;
  std::string remote_;
  std::shared_ptr<Response> pending_;

 private:
  std::chrono::steady_clock::time_point request_deadline_;
  bool first_request_ = true;
};

/// `seconds` as the milliseconds a timer takes.
std::chrono::milliseconds session_millis(double seconds);

}  // namespace pickcell::server
