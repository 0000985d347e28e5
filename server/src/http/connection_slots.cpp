#include "pickcell/server/http/connection_slots.hpp"

namespace pickcell::server {

ConnectionSlots::ConnectionSlots(std::size_t max_total, std::size_t max_per_address)
    : max_total_(max_total), max_per_address_(max_per_address) {}

std::string ConnectionSlots::key_of(const boost::asio::ip::address& client) {
  if (client.is_v6()) {
    const auto v6 = client.to_v6();
    if (v6.is_v4_mapped())
      return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6).to_string();
    // One host commonly has a whole /64 to pick source addresses from.
    auto bytes = v6.to_bytes();
    for (std::size_t i = 8; i < bytes.size(); ++i) bytes[i] = 0;
    return boost::asio::ip::address_v6(bytes).to_string() + "/64";
  }
  return client.to_string();
}

ConnectionSlots::Admission ConnectionSlots::admit(const boost::asio::ip::address& client) {
  const std::string key = key_of(client);
  std::lock_guard lock(mutex_);
  if (open_ >= max_total_) {
    return {nullptr,
            std::to_string(open_) + " connections open, the cap is " + std::to_string(max_total_)};
  }
  std::size_t& from_here = by_address_[key];
  if (from_here >= max_per_address_) {
    return {nullptr, std::to_string(from_here) + " connections open from " + key +
                         ", the cap per address is " + std::to_string(max_per_address_)};
  }
  ++open_;
  ++from_here;
  // The deleter runs when the session (HTTP, then perhaps WebSocket) ends.
  // The pointer only has to be non-null: a refusal is a null slot.
  return {std::shared_ptr<void>(static_cast<void*>(this),
                                [self = shared_from_this(), key](void*) { self->release(key); }),
          {}};
}

void ConnectionSlots::release(const std::string& key) {
  std::lock_guard lock(mutex_);
  --open_;
  const auto it = by_address_.find(key);
  if (it != by_address_.end() && --it->second == 0) by_address_.erase(it);
}

std::size_t ConnectionSlots::open() const {
  std::lock_guard lock(mutex_);
  return open_;
}

std::size_t ConnectionSlots::open_from(const boost::asio::ip::address& client) const {
  const std::string key = key_of(client);
  std::lock_guard lock(mutex_);
  const auto it = by_address_.find(key);
  return it == by_address_.end() ? 0 : it->second;
}

}  // namespace pickcell::server
