#include "pickcell/server/http/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "pickcell/server/http/stream_hub.hpp"
#include "pickcell/server/http/stream_subscription.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

WebsocketSession::WebsocketSession(StreamHub& hub, const ServerLimits& limits, Principal principal,
                                   std::shared_ptr<void> slot)
    : hub_(hub),
      queue_limit_(limits.ws_queue_frames),
      principal_(std::move(principal)),
      slot_(std::move(slot)) {}

WebsocketSession::~WebsocketSession() {
  if (joined_) hub_.leave(this);
}

void WebsocketSession::on_accept(beast::error_code ec) {
  if (ec) return;
  hub_.join(this);
  joined_ = true;
  reply(nlohmann::json{{"topic", "hello"},
                       {"user", principal_.name},
                       {"role", std::string(db::to_string(principal_.role))},
                       {"topics", stream_topics()}}
            .dump());
  do_read();
}

void WebsocketSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) return;  // closed, timed out, or over the message limit: the session ends
  try {
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    StreamSubscription answer = parse_subscription(text);
    if (answer.topics) topics_ = std::move(*answer.topics);
    reply(answer.reply);
  } catch (...) {
    // The last resort: an escaped exception must not end the I/O thread.
    buffer_.consume(buffer_.size());
    spdlog::error("stream: a client message failed outside the parser");
  }
  do_read();
}

void WebsocketSession::send(const std::string& topic, std::shared_ptr<const std::string> frame) {
  net::post(executor(), [self = shared_from_this(), topic, frame = std::move(frame)] {
    self->on_send(topic, frame);
  });
}

void WebsocketSession::reply(const std::string& text) {
  on_send("", std::make_shared<const std::string>(text));
}

void WebsocketSession::on_send(const std::string& topic, std::shared_ptr<const std::string> frame) {
  if (closing_ || (!topic.empty() && !topics_.count(topic))) return;
  // queue_.front() is being written; the oldest of the rest makes room.
  if (queue_.size() >= queue_limit_ + 1) {
    queue_.erase(queue_.begin() + 1);
    ++lost_;
    hub_.count_dropped(1);
  }
  queue_.push_back(std::move(frame));
  if (queue_.size() == 1) do_write();
}

void WebsocketSession::on_write(beast::error_code ec, std::size_t) {
  if (ec) return;
  queue_.pop_front();
  if (lost_ > 0) {
    queue_.push_front(std::make_shared<const std::string>(
        nlohmann::json{{"topic", "lost"}, {"frames", lost_}}.dump()));
    lost_ = 0;
  }
  if (!queue_.empty()) {
    do_write();
  } else if (closing_) {
    do_close();
  }
}

void WebsocketSession::close() {
  net::dispatch(executor(), [self = shared_from_this()] {
    self->begin_close(websocket::close_code::going_away);
  });
}

void WebsocketSession::close(std::string reason) {
  net::post(executor(), [self = shared_from_this(), reason = std::move(reason)] {
    if (self->closing_) return;
    // A close frame's payload is at most 125 bytes, two of them the code;
    // a longer reason is cut, between UTF-8 characters.
    std::size_t length = std::min<std::size_t>(reason.size(), 123);
    if (length < reason.size()) {
      while (length > 0 && (static_cast<unsigned char>(reason[length]) & 0xC0) == 0x80) --length;
    }
    // Nothing more for a credential that no longer holds, but the frame
    // being written (queue_.front()) must finish first.
    if (self->queue_.size() > 1) self->queue_.erase(self->queue_.begin() + 1, self->queue_.end());
    self->lost_ = 0;
    self->begin_close(websocket::close_reason(websocket::close_code::policy_error,
                                              std::string_view(reason).substr(0, length)));
  });
}

void WebsocketSession::begin_close(websocket::close_reason reason) {
  if (closing_) return;
  closing_ = true;
  close_reason_ = std::move(reason);
  // A close is a write: it waits for the frame being written.
  if (queue_.empty()) do_close();
}

}  // namespace pickcell::server
