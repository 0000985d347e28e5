#include "pickcell/server/http/problem.hpp"

#include "pickcell/core/json_input.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::server {
namespace {

/// A message quotes at most this much of what a client sent.
constexpr std::size_t kMaxDetailBytes = 1024;

/// Text for a problem document: bytes that are not UTF-8 are escaped (they
/// should never get here; dump() would throw on them) and long text is cut.
std::string safe_text(const std::string& text, std::size_t max_bytes) {
  if (text.size() <= max_bytes && valid_utf8(text)) return text;
  return valid_utf8(text) ? truncate_utf8(text, max_bytes) : printable(text, max_bytes);
}

/// dump() that cannot throw on a string which is not UTF-8: it is replaced
/// with U+FFFD instead (defence in depth; inputs are checked before).
std::string safe_dump(const nlohmann::json& body) {
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

Response problem_response(http::status status, const std::string& detail,
                          const std::string& pointer, unsigned version, bool keep_alive,
                          const std::string& type, const std::string& title) {
  nlohmann::json body = {
      {"type", type},
      {"title", title.empty() ? std::string(http::obsolete_reason(status)) : title},
      {"status", static_cast<int>(status)},
      {"detail", safe_text(detail, kMaxDetailBytes)}};
  if (!pointer.empty()) body["pointer"] = safe_text(pointer, kMaxPointerBytes);
  Response response{status, version};
  response.set(http::field::content_type, "application/problem+json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(keep_alive);
  response.body() = safe_dump(body);
  response.prepare_payload();
  return response;
}

Response json_response(http::status status, const nlohmann::json& body, const Request& request) {
  Response response{status, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = safe_dump(body);
  response.prepare_payload();
  return response;
}

Response text_response(const Request& request, std::string body, const char* content_type) {
  Response response{http::status::ok, request.version()};
  response.set(http::field::content_type, content_type);
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(body);
  response.prepare_payload();
  return response;
}

Response no_content_response(const Request& request) {
  Response response{http::status::no_content, request.version()};
  response.keep_alive(request.keep_alive());
  return response;
}

}  // namespace pickcell::server
