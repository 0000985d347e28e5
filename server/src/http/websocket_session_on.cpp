#include "pickcell/server/http/websocket_session_on.hpp"

#include "pickcell/server/http/http_session.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

template <class Stream>
WebsocketSessionOn<Stream>::WebsocketSessionOn(Stream&& stream, StreamHub& hub,
                                               const ServerLimits& limits, Principal principal,
                                               std::shared_ptr<void> slot)
    : WebsocketSession(hub, limits, std::move(principal), std::move(slot)), ws_(std::move(stream)) {
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = session_millis(limits.ws_handshake_timeout_s);
  timeout.idle_timeout = session_millis(limits.ws_idle_timeout_s);
  timeout.keep_alive_pings = true;  // a ping at half the idle timeout; no pong closes
  ws_.set_option(timeout);
  ws_.read_message_max(limits.ws_message_limit_bytes);
  if (limits.ws_send_buffer_bytes > 0) {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        net::socket_base::send_buffer_size(static_cast<int>(limits.ws_send_buffer_bytes)), ignored);
  }
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& response) { response.set(http::field::server, "pickcell"); }));
}

template <class Stream>
void WebsocketSessionOn<Stream>::run(Request request) {
  ws_.async_accept(request,
                   beast::bind_front_handler(&WebsocketSessionOn::on_accept, shared_from_this()));
}

template <class Stream>
void WebsocketSessionOn<Stream>::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&WebsocketSessionOn::on_read, shared_from_this()));
}

template <class Stream>
void WebsocketSessionOn<Stream>::do_write() {
  ws_.text(true);
  ws_.async_write(net::buffer(*queue_.front()),
                  beast::bind_front_handler(&WebsocketSessionOn::on_write, shared_from_this()));
}

template <class Stream>
void WebsocketSessionOn<Stream>::do_close() {
  if (!ws_.is_open()) return;
  ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code) {});
}

template class WebsocketSessionOn<beast::tcp_stream>;
template class WebsocketSessionOn<beast::ssl_stream<beast::tcp_stream>>;

}  // namespace pickcell::server
