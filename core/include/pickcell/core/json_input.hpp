#pragma once
// The one way JSON from outside (request bodies, stream messages, recipe and
// config files) is parsed. The limits are checked while parsing, before any
// document exists that a recursive walk could overflow the stack on.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string_view>

namespace pickcell {

/// Limits on JSON from outside.
struct JsonLimits {
  /// Nested objects and arrays. No valid document of ours is deeper than 4.
  std::size_t max_depth = 64;
  /// The text's length in bytes.
  std::size_t max_bytes = 1024 * 1024;
};

/// The longest JSON pointer put into a message or a problem document.
inline constexpr std::size_t kMaxPointerBytes = 256;

/// Parses untrusted JSON. Throws InvalidInput with a message in plain words
/// (`what` names the input: "the body", "config.json") for text that is too
/// long, not UTF-8, not JSON, or nested deeper than the limit. Never throws a
/// library exception.
nlohmann::json parse_json_input(std::string_view text, std::string_view what = "the input",
                                const JsonLimits& limits = {});

/// Appends `key` to a JSON pointer, escaping '~' and '/' (RFC 6901). The
/// result is capped at kMaxPointerBytes.
std::string pointer_child(const std::string& pointer, std::string_view key);

}  // namespace pickcell
