#pragma once
// Accepts connections and gives each its own strand and session. Past the
// connection cap, a new connection gets a 503 and is closed.

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <memory>

#include "pickcell/server/http/io_pool.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

class RequestDispatcher;
class StreamHub;

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Binds and listens; throws IoError if the address cannot be bound.
  Listener(IoPool& pool, const boost::asio::ip::tcp::endpoint& endpoint,
           RequestDispatcher& dispatcher, StreamHub& hub, const ServerLimits& limits);
  void run();
  void stop();
  unsigned short port() const { return port_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);

  IoPool& pool_;
  boost::asio::ip::tcp::acceptor acceptor_;
  RequestDispatcher& dispatcher_;
  StreamHub& hub_;
  const ServerLimits& limits_;
  unsigned short port_ = 0;
  std::shared_ptr<std::atomic<std::size_t>> open_ = std::make_shared<std::atomic<std::size_t>>(0);
};

}  // namespace pickcell::server
