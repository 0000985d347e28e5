#pragma once
// An HTTP session over TLS (HTTPS). The handshake must finish within the
// first-byte timeout, like a plain connection's first request line.

#include <boost/asio/ssl/context.hpp>
#include <boost/beast/ssl.hpp>

#include "pickcell/server/http/http_session.hpp"

namespace pickcell::server {

class SslHttpSession final : public HttpSession {
 public:
  SslHttpSession(boost::asio::ip::tcp::socket&& socket, boost::asio::ssl::context& tls,
                 RequestDispatcher& dispatcher, StreamHub& hub, const ServerLimits& limits,
                 std::shared_ptr<void> slot);
  void run() override;

 private:
  boost::beast::tcp_stream& tcp() override { return boost::beast::get_lowest_layer(stream_); }
  void on_handshake(boost::beast::error_code ec);
  void read_header() override;
  void read_body() override;
  void write(bool keep_alive) override;
  void close() override;
  void upgrade(Principal principal) override;
  std::shared_ptr<SslHttpSession> self();

  boost::beast::ssl_stream<boost::beast::tcp_stream> stream_;
};

}  // namespace pickcell::server
