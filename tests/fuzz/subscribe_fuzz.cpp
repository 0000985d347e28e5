// The stream's {"subscribe": [topics]} message: any text gets a reply frame
// that is JSON, and topics only when the reply says "subscribed".

#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>

#include "pickcell/server/http/stream_subscription.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const pickcell::server::StreamSubscription answer = pickcell::server::parse_subscription(text);
  const nlohmann::json reply = nlohmann::json::parse(answer.reply);  // must be JSON: else abort
  if (answer.topics.has_value() != (reply["topic"] == "subscribed")) std::abort();
  if (answer.topics) {
    for (const std::string& topic : *answer.topics)
      if (!pickcell::server::stream_topics().count(topic)) std::abort();
  }
  return 0;
}
