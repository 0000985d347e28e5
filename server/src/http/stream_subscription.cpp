#include "pickcell/server/http/stream_subscription.hpp"

#include <nlohmann/json.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/json_input.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::server {

using json = nlohmann::json;

const std::set<std::string>& stream_topics() {
  static const std::set<std::string> topics = {"vacuum",   "phase",   "trial",   "state", "alarm",
                                               "chambers", "attempt", "capture", "food"};
  return topics;
}

StreamSubscription parse_subscription(std::string_view text) {
  json message;
  try {
    message = parse_json_input(text, "the message");
  } catch (const InvalidInput&) {
    return {std::nullopt,
            R"({"topic":"error","detail":"a message must be JSON: {\"subscribe\": [topics]}"})"};
  }
  if (!message.is_object() || !message.contains("subscribe") || !message["subscribe"].is_array())
    return {std::nullopt, R"({"topic":"error","detail":"expected {\"subscribe\": [topics]}"})"};
  std::set<std::string> topics;
  for (const auto& t : message["subscribe"]) {
    if (!t.is_string() || !stream_topics().count(t.get<std::string>())) {
      // The client's value is quoted back, cut short: it may be large.
      const std::string quoted = truncate_utf8(t.dump(), 64);
      return {std::nullopt, json{{"topic", "error"},
                                 {"detail", "unknown topic " + quoted},
                                 {"topics", stream_topics()}}
                                .dump(-1, ' ', false, json::error_handler_t::replace)};
    }
    topics.insert(t.get<std::string>());
  }
  std::string reply = json{{"topic", "subscribed"}, {"topics", topics}}.dump();
  return {std::move(topics), std::move(reply)};
}

}  // namespace pickcell::server
