#include "pickcell/server/http/stream_hub.hpp"

#include "pickcell/server/http/websocket_session.hpp"

namespace pickcell::server {

void StreamHub::join(WebsocketSession* session) {
  std::lock_guard lock(mutex_);
  sessions_.insert(session);
}

void StreamHub::leave(WebsocketSession* session) {
  std::lock_guard lock(mutex_);
  sessions_.erase(session);
}

std::vector<std::weak_ptr<WebsocketSession>> StreamHub::snapshot() const {
  std::lock_guard lock(mutex_);
  std::vector<std::weak_ptr<WebsocketSession>> out;
  out.reserve(sessions_.size());
  for (WebsocketSession* s : sessions_) out.push_back(s->weak_from_this());
  return out;
}

void StreamHub::publish(const StreamFrame& frame) {
  for (const auto& weak : snapshot())
    if (auto session = weak.lock()) session->send(frame.topic, frame.text);
}

void StreamHub::close_all() {
  for (const auto& weak : snapshot())
    if (auto session = weak.lock()) session->close();
}

std::size_t StreamHub::clients() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace pickcell::server
