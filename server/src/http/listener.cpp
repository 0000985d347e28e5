#include "pickcell/server/http/listener.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/http/plain_http_session.hpp"
#include "pickcell/server/http/security_headers.hpp"
#include "pickcell/server/http/ssl_http_session.hpp"

namespace pickcell::server {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

const std::string& busy_answer() {
  static const std::string answer = [] {
    const std::string body =
        R"({"type":"about:blank","title":"Service Unavailable","status":503,"detail":"too busy"})";
    std::string head =
        "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/problem+json\r\n"
        "Connection: close\r\nRetry-After: 1\r\n";
    for (const auto& [name, value] : kSecurityHeaders)
      head += std::string(name) + ": " + std::string(value) + "\r\n";
    return head + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return answer;
}

}  // namespace

Listener::Listener(IoPool& pool, const tcp::endpoint& endpoint, RequestDispatcher& dispatcher,
                   StreamHub& hub, const ServerLimits& limits,
                   std::shared_ptr<net::ssl::context> tls)
    : pool_(pool),
      acceptor_(net::make_strand(pool.main())),
      retry_(acceptor_.get_executor()),
      dispatcher_(dispatcher),
      hub_(hub),
      limits_(limits),
      tls_(std::move(tls)),
      slots_(std::make_shared<ConnectionSlots>(limits.max_connections,
                                               limits.max_connections_per_address)) {
  boost::system::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw IoError("cannot listen on " + endpoint.address().to_string() + ":" +
                  std::to_string(endpoint.port()) + " (" + ec.message() + ")");
  }
  port_ = acceptor_.local_endpoint().port();
}

void Listener::run() { do_accept(); }

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->acceptor_.close(ec);
    self->retry_.cancel();
  });
}

void Listener::do_accept() {
  acceptor_.async_accept(net::make_strand(pool_.next()),
                         [self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
                           self->on_accept(ec, std::move(s));
                         });
}

void Listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // Out of file descriptors (or another failure that accepting again at
    // once would repeat): wait a moment instead of spinning.
    spdlog::warn("accept failed: {}", ec.message());
    retry_.expires_after(std::chrono::milliseconds(50));
    retry_.async_wait([self = shared_from_this()](boost::system::error_code wait) {
      if (!wait) self->do_accept();
    });
    return;
  }
  boost::system::error_code gone;
  const auto client = socket.remote_endpoint(gone);
  if (!gone) {
    auto admission = slots_->admit(client.address());
    if (!admission.slot) {
      refuse(std::move(socket), admission.refusal);
    } else if (tls_) {
      std::make_shared<SslHttpSession>(std::move(socket), *tls_, dispatcher_, hub_, limits_,
                                       std::move(admission.slot))
          ->run();
    } else {
      std::make_shared<PlainHttpSession>(std::move(socket), dispatcher_, hub_, limits_,
                                         std::move(admission.slot))
          ->run();
    }
  }
  do_accept();
}

void Listener::refuse(tcp::socket socket, const std::string& why) {
  ++refused_unlogged_;
  const auto now = std::chrono::steady_clock::now();
  if (now - refusal_logged_ >= std::chrono::seconds(1)) {
    spdlog::warn("refused {} connection(s): {}", refused_unlogged_, why);
    refused_unlogged_ = 0;
    refusal_logged_ = now;
  }
  auto held = std::make_shared<tcp::socket>(std::move(socket));
  if (tls_) {
    boost::system::error_code ignored;
    held->close(ignored);
    return;
  }
  net::async_write(*held, net::buffer(busy_answer()),
                   [held](boost::system::error_code, std::size_t) {
                     boost::system::error_code ignored;
                     held->shutdown(tcp::socket::shutdown_both, ignored);
                   });
}

}  // namespace pickcell::server
