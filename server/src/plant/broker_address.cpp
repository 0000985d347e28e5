#include "pickcell/server/plant/broker_address.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "pickcell/server/plant/tls_failure.hpp"

namespace pickcell::server {

BrokerAddress broker_address(std::string_view uri) {
  BrokerAddress address;
  address.tls = uri.rfind("ssl://", 0) == 0;
  address.port = address.tls ? 8883 : 1883;
  const auto scheme_end = uri.find("://");
  std::string_view rest = scheme_end == uri.npos ? uri : uri.substr(scheme_end + 3);
  std::string_view port_text;
  if (!rest.empty() && rest.front() == '[') {
    const auto close = rest.find(']');
    address.host = std::string(rest.substr(1, close == rest.npos ? rest.npos : close - 1));
    if (close != rest.npos && close + 1 < rest.size() && rest[close + 1] == ':')
      port_text = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    address.host = std::string(rest.substr(0, colon));
    if (colon != rest.npos) port_text = rest.substr(colon + 1);
  }
  if (!port_text.empty()) {
    int port = 0;
    for (const char c : port_text) {
      if (c < '0' || c > '9' || port > 65535) return address;  // the checks refuse it earlier
      port = port * 10 + (c - '0');
    }
    address.port = port;
  }
  return address;
}

bool port_accepts(const BrokerAddress& address, std::chrono::milliseconds timeout) {
  namespace asio = boost::asio;
  using asio::ip::tcp;
  asio::io_context io;
  tcp::resolver resolver(io);
  tcp::socket socket(io);
  bool accepted = false;
  resolver.async_resolve(
      address.host, std::to_string(address.port),
      [&](const boost::system::error_code& ec, const tcp::resolver::results_type& endpoints) {
        if (ec) return;
        asio::async_connect(socket, endpoints,
                            [&](const boost::system::error_code& connect_ec, const tcp::endpoint&) {
                              accepted = !connect_ec;
                            });
      });
  io.run_for(timeout);
  return accepted;
}

std::string silent_connect_failure(const BrokerAddress& address,
                                   std::chrono::milliseconds timeout) {
  if (!port_accepts(address, timeout)) return "unreachable (no broker answers there)";
  // Something accepted the connection but gave no MQTT answer.
  if (address.tls)
    return "failed the TLS handshake: the port accepts connections but no TLS handshake "
           "completed " +
           std::string(kPlainListenerHint);
  return "gave no MQTT answer: the port accepts connections but did not answer the MQTT "
         "connect (is it a TLS listener? use ssl:// for it)";
}

}  // namespace pickcell::server
