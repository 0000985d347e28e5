#include "pickcell/server/http/plain_http_session.hpp"

#include <boost/asio/dispatch.hpp>

#include "pickcell/server/http/websocket_session_on.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace net = boost::asio;

PlainHttpSession::PlainHttpSession(net::ip::tcp::socket&& socket, RequestDispatcher& dispatcher,
                                   StreamHub& hub, const ServerLimits& limits,
                                   std::shared_ptr<void> slot)
    : HttpSession(dispatcher, hub, limits, std::move(slot), remote_of(socket)),
      stream_(std::move(socket)) {}

void PlainHttpSession::run() {
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&PlainHttpSession::do_read, shared_from_this()));
}

void PlainHttpSession::read_header() {
  http::async_read_header(
      stream_, buffer_, *parser_,
      beast::bind_front_handler(&PlainHttpSession::on_header, shared_from_this()));
}

void PlainHttpSession::read_body() {
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&PlainHttpSession::on_read, shared_from_this()));
}

void PlainHttpSession::write(bool keep_alive) {
  http::async_write(
      stream_, *pending_,
      beast::bind_front_handler(&PlainHttpSession::on_write, shared_from_this(), keep_alive));
}

void PlainHttpSession::upgrade(Principal principal) {
  std::make_shared<PlainWebsocketSession>(std::move(stream_), hub_, limits_, std::move(principal),
                                          slot_)
      ->run(parser_->release());
}

void PlainHttpSession::close() {
  // A lingering close (as nginx does): stop sending, then read and drop what
  // the client still sends for a moment. Closing with unread bytes would
  // reset the connection and could destroy the response (a 413 sent while
  // the client is still writing its body) before the client reads it.
  beast::error_code ec;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
  if (ec) {
    stream_.socket().close(ec);
    return;
  }
  stream_.expires_after(std::chrono::seconds(1));
  drain();
}

void PlainHttpSession::drain() {
  stream_.async_read_some(net::buffer(scratch_),
                          [self = std::static_pointer_cast<PlainHttpSession>(shared_from_this())](
                              beast::error_code ec, std::size_t) {
                            if (!ec) return self->drain();
                            beast::error_code ignored;
                            self->stream_.socket().close(ignored);
                          });
}

}  // namespace pickcell::server
