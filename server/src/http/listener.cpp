#include "pickcell/server/http/listener.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/http/http_session.hpp"

namespace pickcell::server {

namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(IoPool& pool, const tcp::endpoint& endpoint, RequestDispatcher& dispatcher,
                   StreamHub& hub, const ServerLimits& limits)
    : pool_(pool),
      acceptor_(net::make_strand(pool.main())),
      dispatcher_(dispatcher),
      hub_(hub),
      limits_(limits) {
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
  if (!ec) {
    if (open_->load() >= limits_.max_connections) {
      spdlog::warn("connection refused: {} open, the cap is {}", open_->load(),
                   limits_.max_connections);
      static const std::string kBusy =
          "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/problem+json\r\n"
          "Connection: close\r\nContent-Length: 85\r\n\r\n"
          R"({"type":"about:blank","title":"Service Unavailable","status":503,"detail":"too busy"})";
      auto held = std::make_shared<tcp::socket>(std::move(socket));
      net::async_write(*held, net::buffer(kBusy), [held](boost::system::error_code, std::size_t) {
        boost::system::error_code ignored;
        held->shutdown(tcp::socket::shutdown_both, ignored);
      });
    } else {
      // The slot's deleter gives the connection back when the session ends.
      ++*open_;
      std::shared_ptr<void> slot(nullptr, [open = open_](void*) { --*open; });
      std::make_shared<HttpSession>(std::move(socket), dispatcher_, hub_, limits_, std::move(slot))
          ->run();
    }
  }
  do_accept();
}

}  // namespace pickcell::server
