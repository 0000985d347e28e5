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

}  // namespace pickcell::server
