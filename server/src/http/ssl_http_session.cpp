#include "pickcell/server/http/ssl_http_session.hpp"

#include <boost/asio/dispatch.hpp>

#include "pickcell/server/http/websocket_session_on.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace net = boost::asio;

SslHttpSession::SslHttpSession(net::ip::tcp::socket&& socket, net::ssl::context& tls,
                               RequestDispatcher& dispatcher, StreamHub& hub,
                               const ServerLimits& limits, std::shared_ptr<void> slot)
    : HttpSession(dispatcher, hub, limits, std::move(slot), remote_of(socket)),
      stream_(std::move(socket), tls) {}

std::shared_ptr<SslHttpSession> SslHttpSession::self() {
  return std::static_pointer_cast<SslHttpSession>(shared_from_this());
}

void SslHttpSession::run() {
  net::dispatch(tcp().get_executor(), [self = self()] {
    self->tcp().expires_after(session_millis(self->limits_.first_byte_timeout_s));
    self->stream_.async_handshake(net::ssl::stream_base::server,
                                  beast::bind_front_handler(&SslHttpSession::on_handshake, self));
  });
}

void SslHttpSession::on_handshake(beast::error_code ec) {
  if (ec) {
    // Not TLS, too slow, or no common cipher: nothing to answer over.
    beast::error_code ignored;
    tcp().socket().close(ignored);
    return;
  }
  do_read();
}

void SslHttpSession::read_header() {
  http::async_read_header(stream_, buffer_, *parser_,
                          beast::bind_front_handler(&SslHttpSession::on_header, self()));
}

void SslHttpSession::read_body() {
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&SslHttpSession::on_read, self()));
}

void SslHttpSession::write(bool keep_alive) {
  http::async_write(stream_, *pending_,
                    beast::bind_front_handler(&SslHttpSession::on_write, self(), keep_alive));
}

void SslHttpSession::upgrade(Principal principal) {
  std::make_shared<SslWebsocketSession>(std::move(stream_), hub_, limits_, std::move(principal),
                                        slot_)
      ->run(parser_->release());
}

void SslHttpSession::close() {
  // TLS's own close (close_notify both ways), for at most a second.
  tcp().expires_after(std::chrono::seconds(1));
  stream_.async_shutdown([self = self()](beast::error_code) {
    beast::error_code ignored;
    self->tcp().socket().close(ignored);
  });
}

}  // namespace pickcell::server
