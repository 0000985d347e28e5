#pragma once
// Where a broker URI points, and whether anything listens there: for the
// plant's two MQTT clients, to tell an operator whose connect failed without
// the library saying why whether the broker is down or speaks another
// protocol on that port (ssl:// to a plain listener, tcp:// to a TLS one).

#include <chrono>
#include <string>
#include <string_view>

namespace pickcell::server {

/// The host and port of tcp://host[:port] or ssl://host[:port] (the port
/// defaults to 1883 and 8883); an IPv6 host comes in brackets, returned
/// without them. The URI is one the config checks already accepted.
struct BrokerAddress {
  std::string host;
  int port = 0;
  bool tls = false;
};
BrokerAddress broker_address(std::string_view uri);

/// Whether a TCP connection to the address is accepted within `timeout`
/// (closed again at once).
bool port_accepts(const BrokerAddress& address, std::chrono::milliseconds timeout);

/// The reason for a connect that failed with no answer and no word from the
/// TLS library, after probing the port: unreachable, or the wrong protocol
/// for what listens there.
std::string silent_connect_failure(const BrokerAddress& address, std::chrono::milliseconds timeout);

}  // namespace pickcell::server
