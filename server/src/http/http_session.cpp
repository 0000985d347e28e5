#include "pickcell/server/http/http_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include "pickcell/server/http/request_dispatcher.hpp"
#include "pickcell/server/http/security_headers.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace net = boost::asio;

std::chrono::milliseconds session_millis(double seconds) {
  return std::chrono::milliseconds(static_cast<long>(seconds * 1000));
}

HttpSession::HttpSession(RequestDispatcher& dispatcher, StreamHub& hub, const ServerLimits& limits,
                         std::shared_ptr<void> slot, std::string remote)
    : dispatcher_(dispatcher),
      hub_(hub),
      limits_(limits),
      slot_(std::move(slot)),
      remote_(std::move(remote)) {}

std::string HttpSession::remote_of(const net::ip::tcp::socket& socket) {
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? std::string() : endpoint.address().to_string();
}

void HttpSession::do_read() {
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(limits_.header_limit_bytes));
  parser_->body_limit(limits_.body_limit_bytes);
  // A client that dribbles its request is cut off at the read timeout; one
  // that sends nothing (a fresh socket, or an idle keep-alive one) already at
  // the shorter header deadline, so that it gives its slot back.
  const auto now = std::chrono::steady_clock::now();
  request_deadline_ = now + session_millis(limits_.read_timeout_s);
  const double header_s =
      first_request_ ? limits_.first_byte_timeout_s : limits_.keep_alive_timeout_s;
  first_request_ = false;
  tcp().expires_at(std::min(request_deadline_, now + session_millis(header_s)));
  read_header();
}

void HttpSession::on_header(beast::error_code ec, std::size_t bytes) {
  if (ec || parser_->is_done()) return on_read(ec, bytes);
  // The body has what is left of the read timeout.
  tcp().expires_at(request_deadline_);
  read_body();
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
      tcp().expires_never();  // the WebSocket's own timeouts take over
      return upgrade(std::move(*principal));
    }
    Response refusal = std::move(std::get<Response>(verdict));
    refusal.keep_alive(false);
    return send(std::move(refusal));
  }

  auto request = std::make_shared<const Request>(parser_->release());
  dispatcher_.dispatch_async(request, remote_, [self = shared_from_this()](Response response) {
    // Slow routes answer from the work pool: back to this connection's strand.
    net::post(self->tcp().get_executor(), [self, response = std::move(response)]() mutable {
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
    tcp().socket().close(ignored);
  }
}

void HttpSession::send(Response response) {
  pending_ = std::make_shared<Response>(std::move(response));
  pending_->set(http::field::server, "pickcell");
  // Here, so that every answer on the wire has them: pages, API, errors.
  set_security_headers(*pending_);
  const bool keep_alive = pending_->keep_alive();
  tcp().expires_after(session_millis(limits_.read_timeout_s));
  write(keep_alive);
}

void HttpSession::on_write(bool keep_alive, beast::error_code ec, std::size_t) {
  if (ec) return close();
  pending_.reset();
  if (!keep_alive) return close();
  do_read();
}

}  // namespace pickcell::server
