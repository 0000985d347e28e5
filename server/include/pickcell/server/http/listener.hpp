#pragma once
// Accepts connections and gives each its own strand and session, plain or
// TLS. Past a connection cap (the server's, or the one per client address)
// a plain connection gets a 503 and is closed; a TLS one is just closed, as
// answering would first cost the handshake the cap is there to save.

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <memory>

#include "pickcell/server/http/connection_slots.hpp"
#include "pickcell/server/http/io_pool.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

class RequestDispatcher;
class StreamHub;

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Binds and listens; throws IoError if the address cannot be bound. With a
  /// `tls` context every connection is HTTPS / WSS.
  Listener(IoPool& pool, const boost::asio::ip::tcp::endpoint& endpoint,
           RequestDispatcher& dispatcher, StreamHub& hub, const ServerLimits& limits,
           std::shared_ptr<boost::asio::ssl::context> tls = nullptr);
  void run();
  void stop();
  unsigned short port() const { return port_; }
  const ConnectionSlots& slots() const { return *slots_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);
  void refuse(boost::asio::ip::tcp::socket socket, const std::string& why);

  IoPool& pool_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_;
  RequestDispatcher& dispatcher_;
  StreamHub& hub_;
  const ServerLimits& limits_;
  std::shared_ptr<boost::asio::ssl::context> tls_;
  unsigned short port_ = 0;
  std::shared_ptr<ConnectionSlots> slots_;
  // Refusals are logged at most once a second (with their count): a flood
  // of them must not become a flood of log lines.
  std::size_t refused_unlogged_ = 0;
  std::chrono::steady_clock::time_point refusal_logged_{};
};

}  // namespace pickcell::server
