#pragma once
// The server's connection caps: a global one, and one per client address so
// that a single client cannot take every slot (idle sockets from one address
// would otherwise lock everyone else out).

#include <boost/asio/ip/address.hpp>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace pickcell::server {

/// Counts open connections, overall and per client address. IPv6 clients
/// count per /64, the block one host is usually given.
class ConnectionSlots : public std::enable_shared_from_this<ConnectionSlots> {
 public:
  /// A connection's place: `slot` is held for the connection's life and gives
  /// the place back when its last copy goes; null when refused, and then
  /// `refusal` says which cap was reached.
  struct Admission {
    std::shared_ptr<void> slot;
    std::string refusal;
  };

  ConnectionSlots(std::size_t max_total, std::size_t max_per_address);
  /// Thread-safe; slots may be given back on any thread.
  Admission admit(const boost::asio::ip::address& client);
  std::size_t open() const;
  std::size_t open_from(const boost::asio::ip::address& client) const;

 private:
  static std::string key_of(const boost::asio::ip::address& client);
  void release(const std::string& key);

  const std::size_t max_total_;
  const std::size_t max_per_address_;
  mutable std::mutex mutex_;
  std::size_t open_ = 0;
  std::map<std::string, std::size_t> by_address_;
};

}  // namespace pickcell::server
