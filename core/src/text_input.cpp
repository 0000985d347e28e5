#include "pickcell/core/text_input.hpp"

#include <algorithm>

namespace pickcell {
namespace {

/// The length of the UTF-8 sequence at `i`, or 0 if it is malformed.
std::size_t sequence_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  unsigned char low = 0x80;  // the allowed range of the second byte (RFC 3629, table 3-7)
  unsigned char high = 0xbf;
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2;
  } else if (lead == 0xe0) {
    length = 3;
    low = 0xa0;  // no overlong forms
  } else if (lead == 0xed) {
    length = 3;
    high = 0x9f;  // no UTF-16 surrogates
  } else if (lead >= 0xe1 && lead <= 0xef) {
    length = 3;
  } else if (lead == 0xf0) {
    length = 4;
    low = 0x90;
  } else if (lead >= 0xf1 && lead <= 0xf3) {
    length = 4;
  } else if (lead == 0xf4) {
    length = 4;
    high = 0x8f;  // nothing above U+10FFFF
  } else {
    return 0;  // 0x80-0xc1 and 0xf5-0xff never start a character
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (std::size_t k = 2; k < length; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf) return 0;
  return length;
}

bool control(unsigned char c) { return c < 0x20 || c == 0x7f; }

}  // namespace

std::size_t invalid_utf8_at(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t length = sequence_length(text, i);
    if (length == 0) return i;
    i += length;
  }
  return std::string_view::npos;
}

bool valid_utf8(std::string_view text) { return invalid_utf8_at(text) == std::string_view::npos; }

bool has_control_bytes(std::string_view text) {
  for (char c : text)
    if (control(static_cast<unsigned char>(c))) return true;
  return false;
}

std::string printable(std::string_view text, std::size_t max_bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  // The common case, on every request's log line: short plain ASCII, as is.
  if (text.size() <= max_bytes && std::all_of(text.begin(), text.end(), [](char c) {
        return c >= 0x20 && c < 0x7f && c != '\\';
      }))
    return std::string(text);
  std::string out;
  out.reserve(std::min(text.size(), max_bytes) + 8);
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= max_bytes) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = sequence_length(text, i);
    if (length == 0 || (length == 1 && (control(c) || c == '\\'))) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
      ++i;
    } else {
      out.append(text.substr(i, length));
      i += length;
    }
  }
  return out;
}

std::string truncate_utf8(std::string text, std::size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  std::size_t cut = max_bytes;
  // Back up to the start of a character (continuation bytes are 10xxxxxx).
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xc0) == 0x80) --cut;
  text.resize(cut);
  text += "...";
  return text;
}

}  // namespace pickcell
