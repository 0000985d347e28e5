#pragma once
// Checks and escapes for text that comes from outside (the network, files).
// Bytes that are not UTF-8 must never reach a JSON document (nlohmann's
// dump() throws on them) nor a log line (control bytes would forge lines).

#include <cstddef>
#include <string>
#include <string_view>

namespace pickcell {

/// True if `text` is well-formed UTF-8 (no overlong forms, no surrogates,
/// nothing above U+10FFFF).
bool valid_utf8(std::string_view text);

/// The offset of the first byte that breaks UTF-8, or npos when the text is valid.
std::size_t invalid_utf8_at(std::string_view text);

/// True if the text holds an ASCII control character (below 0x20, or 0x7f).
bool has_control_bytes(std::string_view text);

/// Text safe for a log line or a message: valid UTF-8 without control bytes.
/// Other bytes are written as \xNN, and text beyond `max_bytes` is cut with "...".
std::string printable(std::string_view text, std::size_t max_bytes = 256);

/// Cuts valid UTF-8 to at most `max_bytes` without splitting a character,
/// marking the cut with "...".
std::string truncate_utf8(std::string text, std::size_t max_bytes);

}  // namespace pickcell
