#include "pickcell/core/json_input.hpp"

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;

/// Thrown from the parser callback to stop at the depth limit.
struct TooDeep {};

}  // namespace

json parse_json_input(std::string_view text, std::string_view what, const JsonLimits& limits) {
  const std::string name(what);
  if (text.size() > limits.max_bytes) {
    throw InvalidInput(name + " is " + std::to_string(text.size()) + " bytes; at most " +
                       std::to_string(limits.max_bytes) + " are accepted");
  }
  // nlohmann checks strings only; this also names the byte in plain words.
  if (const std::size_t bad = invalid_utf8_at(text); bad != std::string_view::npos) {
    throw InvalidInput(name + " is not valid UTF-8 (byte " + std::to_string(bad) + ")");
  }
  // nlohmann's lexer takes a NUL byte for the end of the input and would
  // accept `{}\0anything`; JSON text never holds a raw NUL (strings escape it).
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    throw InvalidInput(name + " is not valid JSON (malformed JSON at byte " + std::to_string(nul) +
                       ": a NUL byte)");
  }
  // The callback sees every container as it opens, with the number of
  // containers around it: the parse stops there, before anything deeper is
  // built. (nlohmann's parser itself keeps its stack on the heap.)
  const auto max_depth = static_cast<int>(limits.max_depth);
  const json::parser_callback_t limit = [max_depth](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= max_depth) {
      throw TooDeep{};
    }
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), limit, /*allow_exceptions=*/true,
                       /*ignore_comments=*/false);
  } catch (const TooDeep&) {
    throw InvalidInput(name + " is nested deeper than " + std::to_string(limits.max_depth) +
                       " levels");
  } catch (const json::parse_error& e) {
    // e.what() is the library's wording: only the position goes out.
    throw InvalidInput(name + " is not valid JSON (malformed JSON at byte " +
                       std::to_string(e.byte) + ")");
  } catch (const json::exception&) {
    throw InvalidInput(name + " is not valid JSON");
  }
}

std::string pointer_child(const std::string& pointer, std::string_view key) {
  std::string out = pointer;
  out += '/';
  for (char c : key) {
    if (out.size() > kMaxPointerBytes) break;  // truncate_utf8 marks the cut
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return truncate_utf8(std::move(out), kMaxPointerBytes);
}

}  // namespace pickcell
