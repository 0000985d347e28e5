#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

Response problem_response(http::status status, const std::string& detail,
                          const std::string& pointer, unsigned version, bool keep_alive) {
  nlohmann::json body = {{"type", "about:blank"},
                         {"title", std::string(http::obsolete_reason(status))},
                         {"status", static_cast<int>(status)},
                         {"detail", detail}};
  if (!pointer.empty()) body["pointer"] = pointer;
  Response response{status, version};
  response.set(http::field::content_type, "application/problem+json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(keep_alive);
  response.body() = body.dump();
  response.prepare_payload();
  return response;
}

Response json_response(http::status status, const nlohmann::json& body, const Request& request) {
  Response response{status, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = body.dump();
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
