#pragma once
// Test helpers: a blocking Beast HTTP client and WebSocket client on loopback,
// and requests built for socket-free dispatch.

#include <sys/socket.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pickcell::test {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Headers = std::vector<std::pair<std::string, std::string>>;
using HttpRequest = http::request<http::string_body>;
using HttpResponse = http::response<http::string_body>;

/// A request as a client would send it; a body is sent as JSON.
inline HttpRequest make_request(http::verb method, const std::string& target,
                                const std::string& body = "", const Headers& headers = {}) {
  HttpRequest request{method, target, 11};
  request.set(http::field::host, "127.0.0.1");
  if (!body.empty()) request.set(http::field::content_type, "application/json");
  for (const auto& [name, value] : headers) request.set(name, value);
  request.body() = body;
  request.prepare_payload();
  return request;
}

inline Headers bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

/// A browser's session: the cookie from a login answer's Set-Cookie, and the
/// CSRF token from its body. The cookie's secret is never in the body.
struct BrowserSession {
  std::string cookie;  ///< "pickcell_session=..."
  std::string csrf;
  static BrowserSession from_login(const HttpResponse& response) {
    const std::string set_cookie(response[http::field::set_cookie]);
    BrowserSession session{set_cookie.substr(0, set_cookie.find(';')), ""};
    const auto body = nlohmann::json::parse(response.body(), nullptr, false);
    if (body.is_object() && body.contains("csrf")) session.csrf = body["csrf"];
    return session;
  }
  /// The cookie and the CSRF token, as the console sends them on a change.
  Headers headers() const { return {{"Cookie", cookie}, {"X-CSRF-Token", csrf}}; }
  /// The secret after "pickcell_session=".
  std::string secret() const { return cookie.substr(cookie.find('=') + 1); }
};

/// One keep-alive connection.
class HttpClient {
 public:
  explicit HttpClient(unsigned short port) : stream_(io_) {
    stream_.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  }
  HttpResponse send(const HttpRequest& request) {
    // The server may answer (413) and stop reading before the body is sent:
    // a failed write still leaves its answer to read.
    beast::error_code ec;
    http::write(stream_, request, ec);
    return read();
  }
  HttpResponse send(http::verb method, const std::string& target, const std::string& body = "",
                    const Headers& headers = {}) {
    return send(make_request(method, target, body, headers));
  }
  HttpResponse read() {
    HttpResponse response;
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 << 20);
    http::read(stream_, buffer_, parser);
    return parser.release();
  }
  /// Writes raw bytes (for malformed or slow requests).
  void write_raw(const std::string& bytes) { net::write(stream_.socket(), net::buffer(bytes)); }
  /// True once the server has closed the connection (reads EOF or reset).
  bool closed_by_server() {
    beast::error_code ec;
    char byte;
    stream_.socket().read_some(net::buffer(&byte, 1), ec);
    return ec == net::error::eof || ec == net::error::connection_reset;
  }
  beast::tcp_stream& stream() { return stream_; }

 private:
  net::io_context io_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

/// A WebSocket client of the stream.
class StreamClient {
 public:
  /// A receive buffer of a few KiB makes a client that stops reading push back
  /// on the server within a few frames.
  /// `token` is an API token, sent as ?token= (none if empty); `headers` go
  /// with the upgrade request (a session's Cookie, say).
  StreamClient(unsigned short port, const std::string& token, const std::string& origin = "",
               int receive_buffer_bytes = 0, const Headers& headers = {})
      : ws_(io_) {
    auto& socket = ws_.next_layer();
    socket.open(tcp::v4());
    if (receive_buffer_bytes > 0)
      socket.set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes));
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    // A read that waits more than 20 s fails the test instead of hanging it.
    const timeval timeout{20, 0};
    setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ws_.set_option(beast::websocket::stream_base::decorator(
        [origin, headers](beast::websocket::request_type& request) {
          if (!origin.empty()) request.set(http::field::origin, origin);
          for (const auto& [name, value] : headers) request.set(name, value);
        }));
    ws_.handshake("127.0.0.1:" + std::to_string(port),
                  token.empty() ? "/api/v1/stream" : "/api/v1/stream?token=" + token);
  }
  /// Reads (and drops) frames until the server closes the stream; its close
  /// frame's code and reason. Throws if the connection ends without one.
  beast::websocket::close_reason read_until_closed() {
    beast::flat_buffer buffer;
    for (;;) {
      beast::error_code ec;
      ws_.read(buffer, ec);
      if (ec == beast::websocket::error::closed) return ws_.reason();
      if (ec) throw beast::system_error(ec);
      buffer.consume(buffer.size());
    }
  }
  void subscribe(const std::vector<std::string>& topics) {
    ws_.write(net::buffer(nlohmann::json{{"subscribe", topics}}.dump()));
  }
  nlohmann::json next() {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    return nlohmann::json::parse(beast::buffers_to_string(buffer.data()));
  }
  /// Reads frames until one has the topic (returns it) or `max_frames` pass.
  nlohmann::json next_of(const std::string& topic, int max_frames = 100000) {
    for (int i = 0; i < max_frames; ++i) {
      nlohmann::json frame = next();
      if (frame["topic"] == topic) return frame;
    }
    return nullptr;
  }
  beast::websocket::stream<tcp::socket>& ws() { return ws_; }

 private:
  net::io_context io_;
  beast::websocket::stream<tcp::socket> ws_;
};

}  // namespace pickcell::test
