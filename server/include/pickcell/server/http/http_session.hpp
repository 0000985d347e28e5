#pragma once
// One HTTP/1.1 connection (after Beast's advanced_server): keep-alive, one
// request at a time on the connection's strand, a timeout on every read (the
// headers and body must arrive in time, against slow-loris), header and body
// limits, and the upgrade of /api/v1/stream to a WebSocket.

#include <array>
#include <boost/beast/core.hpp>
#include <memory>
#include <optional>

#include "pickcell/server/http/http_types.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

class RequestDispatcher;
class StreamHub;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket&& socket, RequestDispatcher& dispatcher, StreamHub& hub,
              const ServerLimits& limits, std::shared_ptr<void> slot);
  void run();

 private:
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void send(Response response);
  void on_write(bool keep_alive, boost::beast::error_code ec, std::size_t bytes);
  void close();
  void drain();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  RequestDispatcher& dispatcher_;
  StreamHub& hub_;
  const ServerLimits& limits_;
  std::shared_ptr<void> slot_;
  std::string remote_;
  std::shared_ptr<Response> pending_;
  std::array<char, 4096> scratch_{};
};

}  // namespace pickcell::server
