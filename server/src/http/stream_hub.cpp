#include "pickcell/server/http/stream_hub.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <map>

#include "pickcell/server/http/websocket_session.hpp"

namespace pickcell::server {

/// The re-check timer; only touched on its context's thread, apart from `stopped`.
struct StreamHub::Rechecks {
  Rechecks(boost::asio::io_context& io, std::chrono::milliseconds every, CredentialCheck check)
      : timer(io), period(every), why_not(std::move(check)) {}
  boost::asio::steady_timer timer;
  std::chrono::milliseconds period;
  CredentialCheck why_not;
  std::atomic<bool> stopped{false};
};

StreamHub::StreamHub() = default;
StreamHub::~StreamHub() = default;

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

void StreamHub::recheck(const CredentialCheck& why_not) {
  // Keyed by kind and hash: the console's tabs share one session, say.
  std::map<std::pair<Principal::Via, std::string>, std::optional<std::string>> verdicts;
  for (const auto& weak : snapshot()) {
    const auto session = weak.lock();
    if (!session) continue;
    const Principal& principal = session->principal();
    const auto key = std::pair{principal.via, principal.credential_hash};
    auto found = verdicts.find(key);
    if (found == verdicts.end()) {
      try {
        found = verdicts.emplace(key, why_not(principal)).first;
      } catch (const std::exception& e) {
        // The store may be busy for a moment: the next round checks again.
        spdlog::warn("cannot check the stream credential of {}: {}", principal.name, e.what());
        continue;
      }
    }
    if (found->second) {
      spdlog::info("closing the stream of {}: {}", principal.name, *found->second);
      session->close(*found->second);
    }
  }
}

void StreamHub::start_rechecks(boost::asio::io_context& io, std::chrono::milliseconds period,
                               CredentialCheck why_not) {
  rechecks_ = std::make_shared<Rechecks>(io, period, std::move(why_not));
  arm_recheck();
}

void StreamHub::arm_recheck() {
  rechecks_->timer.expires_after(rechecks_->period);
  // Weak: the hub owns the timer, and the context (which outlives the hub)
  // may still hold this handler after the hub is gone.
  rechecks_->timer.async_wait(
      [this, weak = std::weak_ptr<Rechecks>(rechecks_)](boost::system::error_code ec) {
        const auto rechecks = weak.lock();
        if (ec || !rechecks || rechecks->stopped) return;
        recheck(rechecks->why_not);
        arm_recheck();
      });
}

void StreamHub::stop_rechecks() {
  if (!rechecks_) return;
  rechecks_->stopped = true;
  boost::asio::post(rechecks_->timer.get_executor(), [weak = std::weak_ptr<Rechecks>(rechecks_)] {
    if (const auto rechecks = weak.lock()) rechecks->timer.cancel();
  });
}

std::size_t StreamHub::clients() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace pickcell::server
