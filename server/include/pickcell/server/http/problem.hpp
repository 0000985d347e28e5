#pragma once
// Errors as RFC 9457 problem documents (application/problem+json). Handlers
// throw ApiError; the dispatcher also maps pickcell's own exception tree:
// InvalidInput → 400 (with the field's JSON pointer), NotFound → 404,
// StateError → 409 (RecipeForAnotherCell with a type and title of its own),
// IoError → 503.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

/// An HTTP error a handler decided on.
class ApiError : public std::runtime_error {
 public:
  ApiError(http::status status, std::string detail, std::string pointer = {})
      : std::runtime_error(detail), status_(status), pointer_(std::move(pointer)) {}
  http::status status() const { return status_; }
  const std::string& pointer() const { return pointer_; }
  /// Headers the response must carry (Allow for 405, Retry-After for 429).
  ApiError& with_header(std::string name, std::string value) {
    headers_.emplace_back(std::move(name), std::move(value));
    return *this;
  }
  const std::vector<std::pair<std::string, std::string>>& headers() const { return headers_; }

 private:
  http::status status_;
  std::string pointer_;
  std::vector<std::pair<std::string, std::string>> headers_;
};

/// A problem+json response: type about:blank, the status's reason as title,
/// unless the problem has a type and title of its own.
Response problem_response(http::status status, const std::string& detail,
                          const std::string& pointer, unsigned version, bool keep_alive,
                          const std::string& type = "about:blank", const std::string& title = "");

/// A JSON response.
Response json_response(http::status status, const nlohmann::json& body, const Request& request);
/// A 200 response with a body of the given Content-Type.
Response text_response(const Request& request, std::string body, const char* content_type);
/// A 204 answer.
Response no_content_response(const Request& request);

}  // namespace pickcell::server
