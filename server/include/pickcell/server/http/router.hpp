#pragma once
// The REST routes as a table (after Crow): method, path pattern, the right it
// needs and the handler. Handlers take a request in and give a response out,
// so they are tested without sockets.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pickcell/server/auth/rights.hpp"
#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

/// What a handler gets: the request, its decoded path and query, the path's
/// {parameters}, and who asked.
struct RequestContext {
  const Request& request;
  std::string path;
  std::map<std::string, std::string> query;
  std::map<std::string, std::string> params;
  std::optional<Principal> principal;
  std::string remote;
  /// Set by a handler that wants its call written to the audit log with this
  /// target (the dispatcher audits every mutating request anyway).
  std::string audit_target;
  /// Extra response headers (Set-Cookie on login).
  std::vector<std::pair<std::string, std::string>> response_headers;

  const std::string& param(const std::string& name) const { return params.at(name); }
  std::string query_or(const std::string& name, const std::string& fallback) const;
};

using Handler = std::function<Response(RequestContext&)>;

/// One row of the table.
struct Route {
  http::verb method;
  std::string pattern;  ///< "/api/v1/recipes/{id}"
  Right right;
  Handler handler;
  /// Slow handlers (password hashing, large queries) run off the I/O threads.
  bool slow = false;
};

/// The result of matching a request against the table.
struct RouteMatch {
  const Route* route = nullptr;  ///< null: no route for this method
  std::map<std::string, std::string> params;
  std::vector<http::verb> allowed;  ///< methods the path has (for 405)
};

class Router {
 public:
  void add(Route route);
  /// No path matched: an empty `allowed`; a path but not the method: route null.
  RouteMatch match(http::verb method, const std::string& path) const;
  const std::vector<Route>& routes() const { return routes_; }

 private:
  /// A pattern's segments, split once when its route is added: matching runs
  /// on every request, so it splits only the request's path.
  struct Segment {
    std::string text;   ///< the literal, or the parameter's name
    bool is_parameter;  ///< "{id}"
  };
  std::vector<Route> routes_;
  std::vector<std::vector<Segment>> patterns_;  ///< one per route, same order
};

/// Percent-decodes a URL component; throws ApiError 400 for a bad escape.
std::string url_decode(std::string_view text, bool plus_is_space = false);
/// Splits a target into its decoded path and query parameters.
void split_target(std::string_view target, std::string& path,
                  std::map<std::string, std::string>& query);

}  // namespace pickcell::server
