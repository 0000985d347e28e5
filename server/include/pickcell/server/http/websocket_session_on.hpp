#pragma once
// The stream client's WebSocket I/O over one kind of stream: plain TCP (ws)
// or TLS (wss). Beast's own timeouts: the handshake, and the idle timeout
// with pings at half of it.

#include <boost/beast/ssl.hpp>

#include "pickcell/server/http/websocket_session.hpp"

namespace pickcell::server {

template <class Stream>
class WebsocketSessionOn final : public WebsocketSession {
 public:
  /// Takes over the HTTP session's stream.
  WebsocketSessionOn(Stream&& stream, StreamHub& hub, const ServerLimits& limits,
                     Principal principal, std::shared_ptr<void> slot);
  void run(Request request) override;

 private:
  boost::asio::any_io_executor executor() override { return ws_.get_executor(); }
  void do_read() override;
  void do_write() override;
  void do_close() override;

  boost::beast::websocket::stream<Stream> ws_;
};

using PlainWebsocketSession = WebsocketSessionOn<boost::beast::tcp_stream>;
using SslWebsocketSession = WebsocketSessionOn<boost::beast::ssl_stream<boost::beast::tcp_stream>>;

extern template class WebsocketSessionOn<boost::beast::tcp_stream>;
extern template class WebsocketSessionOn<boost::beast::ssl_stream<boost::beast::tcp_stream>>;

}  // namespace pickcell::server
