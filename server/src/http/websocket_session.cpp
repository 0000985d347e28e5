#include "pickcell/server/http/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "pickcell/server/http/stream_hub.hpp"

namespace pickcell::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

const std::set<std::string>& stream_topics() {
  static const std::set<std::string> topics = {"vacuum", "phase", "trial", "state", "alarm"};
  return topics;
}

WebsocketSession::WebsocketSession(net::ip::tcp::socket&& socket, StreamHub& hub,
                                   const ServerLimits& limits, Principal principal,
                                   std::shared_ptr<void> slot)
    : ws_(std::move(socket)),
      hub_(hub),
      queue_limit_(limits.ws_queue_frames),
      principal_(std::move(principal)),
      slot_(std::move(slot)) {
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout =
      std::chrono::milliseconds(static_cast<long>(limits.ws_handshake_timeout_s * 1000));
  timeout.idle_timeout =
      std::chrono::milliseconds(static_cast<long>(limits.ws_idle_timeout_s * 1000));
  timeout.keep_alive_pings = true;  // a ping at half the idle timeout; no pong closes
  ws_.set_option(timeout);
  ws_.read_message_max(limits.ws_message_limit_bytes);
  if (limits.ws_send_buffer_bytes > 0) {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        net::socket_base::send_buffer_size(static_cast<int>(limits.ws_send_buffer_bytes)), ignored);
  }
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& response) { response.set(http::field::server, "pickcell"); }));
}

WebsocketSession::~WebsocketSession() {
  if (joined_) hub_.leave(this);
}

void WebsocketSession::run(Request request) {
  ws_.async_accept(request,
                   beast::bind_front_handler(&WebsocketSession::on_accept, shared_from_this()));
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

void WebsocketSession::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&WebsocketSession::on_read, shared_from_this()));
}

void WebsocketSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) return;  // closed, timed out, or over the message limit: the session ends
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  nlohmann::json message;
  try {
    message = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    reply(R"({"topic":"error","detail":"a message must be JSON: {\"subscribe\": [topics]}"})");
    return do_read();
  }
  if (!message.is_object() || !message.contains("subscribe") || !message["subscribe"].is_array()) {
    reply(R"({"topic":"error","detail":"expected {\"subscribe\": [topics]}"})");
    return do_read();
  }
  std::set<std::string> topics;
  for (const auto& t : message["subscribe"]) {
    if (!t.is_string() || !stream_topics().count(t.get<std::string>())) {
      reply(nlohmann::json{
          {"topic", "error"}, {"detail", "unknown topic " + t.dump()}, {"topics", stream_topics()}}
                .dump());
      return do_read();
    }
    topics.insert(t.get<std::string>());
  }
  topics_ = std::move(topics);
  reply(nlohmann::json{{"topic", "subscribed"}, {"topics", topics_}}.dump());
  do_read();
}

void WebsocketSession::send(const std::string& topic, std::shared_ptr<const std::string> frame) {
  net::post(ws_.get_executor(), [self = shared_from_this(), topic, frame = std::move(frame)] {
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

void WebsocketSession::do_write() {
  ws_.text(true);
  ws_.async_write(net::buffer(*queue_.front()),
                  beast::bind_front_handler(&WebsocketSession::on_write, shared_from_this()));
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
  net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
    if (self->closing_) return;
    self->closing_ = true;
    // A close is a write: it waits for the frame being written.
    if (self->queue_.empty()) self->do_close();
  });
}

void WebsocketSession::close(std::string reason) {
  net::post(ws_.get_executor(), [self = shared_from_this(), reason = std::move(reason)]() mutable {
    if (self->closing_) return;
    self->closing_ = true;
    self->close_reason_ = {websocket::close_code::policy_error, std::move(reason)};
    // Nothing more for a credential that no longer holds, but the frame
    // being written (queue_.front()) must finish first.
    if (self->queue_.size() > 1) self->queue_.erase(self->queue_.begin() + 1, self->queue_.end());
    self->lost_ = 0;
    if (self->queue_.empty()) self->do_close();
  });
}

void WebsocketSession::do_close() {
  if (!ws_.is_open()) return;
  ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code) {});
}

}  // namespace pickcell::server
