#pragma once
// A stream client's message, {"subscribe": [topics]}, read without a socket:
// the WebSocket session calls it for each message, and a fuzz target feeds it
// hostile text.

#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace pickcell::server {

/// The topics a client may subscribe to (also declared in websocket_session.hpp).
const std::set<std::string>& stream_topics();

/// What a message asks for, and the frame that answers it.
struct StreamSubscription {
  /// The new set of topics; empty optional when the message is refused.
  std::optional<std::set<std::string>> topics;
  /// The reply frame: {"topic": "subscribed", ...} or {"topic": "error", ...}.
  std::string reply;
};

/// Parses a client's message. Never throws on bad input: a message that is
/// not JSON, too deep, of the wrong shape or naming an unknown topic gets an
/// error reply.
StreamSubscription parse_subscription(std::string_view text);

}  // namespace pickcell::server
