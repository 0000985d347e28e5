#include "pickcell/server/http/http_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include "pickcell/server/http/request_dispatcher.hpp"
#include "pickcell/server/http/websocket_session.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace net = boost::asio;

namespace {
std::chrono::milliseconds millis(double seconds) {
  return std::chrono::milliseconds(static_cast<long>(seconds * 1000));
}
}  // namespace

HttpSession::HttpSession(net::ip::tcp::socket&& socket, RequestDispatcher& dispatcher,
                         StreamHub& hub, const ServerLimits& limits, std::shared_ptr<void> slot)
    : stream_(std::move(socket)),
      dispatcher_(dispatcher),
      hub_(hub),
      limits_(limits),
      slot_(std::move(slot)) {
  beast::error_code ec;
  const auto endpoint = stream_.socket().remote_endpoint(ec);
  if (!ec) remote_ = endpoint.address().to_string();
}

void HttpSession::run() {
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
}

void HttpSession::do_read() {
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(limits_.header_limit_bytes));
  parser_->body_limit(limits_.body_limit_bytes);
  // One deadline for the whole request: a client that dribbles it is cut off.
  stream_.expires_after(millis(limits_.read_timeout_s));
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

// The function-try-block is the session's last resort (see its catch).
void HttpSession::on_read(beast::error_code ec, std::size_t) try {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == net::error::operation_aborted) {
    return close();
  }
  const unsigned version = parser_->get().version() ? parser_->get().version() : 11;
  if (ec == http::error::body_limit) {
    return send(dispatcher_.error_response(
        http::status::payload_too_large,
        "the body is over " + std::to_string(limits_.body_limit_bytes) + " bytes", version));
  }
  if (ec == http::error::header_limit) {
    return send(dispatcher_.error_response(
        http::status::request_header_fields_too_large,
        "the headers are over " + std::to_string(limits_.header_limit_bytes) + " bytes", version));
  }
  if (ec) {
    if (ec.category() == make_error_code(http::error::bad_target).category())
      return send(dispatcher_.error_response(http::status::bad_request,
                                             "malformed HTTP request: " + ec.message(), version));
    return close();
  }

  if (beast::websocket::is_upgrade(parser_->get()) &&
      RequestDispatcher::is_stream_target(parser_->get())) {
    auto verdict = dispatcher_.authorize_stream(parser_->get());
    if (auto* principal = std::get_if<Principal>(&verdict)) {
      stream_.expires_never();  // the WebSocket's own timeouts take over
      std::make_shared<WebsocketSession>(stream_.release_socket(), hub_, limits_,
                                         std::move(*principal), slot_)
          ->run(parser_->release());
      return;
    }
    Response refusal = std::move(std::get<Response>(verdict));
    refusal.keep_alive(false);
    return send(std::move(refusal));
  }

  auto request = std::make_shared<const Request>(parser_->release());
  dispatcher_.dispatch_async(request, remote_, [self = shared_from_this()](Response response) {
    // Slow routes answer from the work pool: back to this connection's strand.
    net::post(self->stream_.get_executor(), [self, response = std::move(response)]() mutable {
      self->send(std::move(response));
    });
  });
} catch (...) {
  // Whatever escaped the dispatcher answers this one request with a 500 and
  // ends the connection; the I/O thread and every other client go on.
  spdlog::error("internal error on a request from {}: it failed outside the dispatcher", remote_);
  try {
    send(dispatcher_.error_response(http::status::internal_server_error, "internal error", 11));
  } catch (...) {
    beast::error_code ignored;
    stream_.socket().close(ignored);
  }
}

void HttpSession::send(Response response) {
  pending_ = std::make_shared<Response>(std::move(response));
  pending_->set(http::field::server, "pickcell");
  const bool keep_alive = pending_->keep_alive();
  stream_.expires_after(millis(limits_.read_timeout_s));
  http::async_write(
      stream_, *pending_,
      beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), keep_alive));
}

void HttpSession::on_write(bool keep_alive, beast::error_code ec, std::size_t) {
  if (ec) return close();
  pending_.reset();
  if (!keep_alive) return close();
  do_read();
}

void HttpSession::close() {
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

void HttpSession::drain() {
  stream_.async_read_some(net::buffer(scratch_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t) {
                            if (!ec) return self->drain();
                            beast::error_code ignored;
                            self->stream_.socket().close(ignored);
                          });
}

}  // namespace pickcell::server
