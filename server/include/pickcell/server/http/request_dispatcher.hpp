#pragma once
// A request's way through the server, without sockets: route match (404,
// 405 with Allow), authentication (401), rights (403), the CSRF check on
// cookie-authenticated mutating requests, the JSON content type (415), the
// handler, the mapping of errors to problem documents, the audit log and one
// log line. Paths outside /api go to the static files.

#include <boost/asio/thread_pool.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "pickcell/db/access_store.hpp"
#include "pickcell/server/auth/authenticator.hpp"
#include "pickcell/server/http/request_metrics.hpp"
#include "pickcell/server/http/router.hpp"
#include "pickcell/server/http/static_files.hpp"

namespace pickcell::server {

class RequestDispatcher {
 public:
  RequestDispatcher(Router router, Authenticator& auth, db::AccessStore& access,
                    std::unique_ptr<StaticFiles> static_files, RequestMetrics& metrics,
                    std::vector<std::string> allowed_origins, std::string served_scheme = "http",
                    int slow_threads = 2);
  ~RequestDispatcher();

  /// The whole pipeline, on the calling thread.
  Response dispatch(const Request& request, const std::string& remote);
  /// The same, with slow routes moved to the work pool; `done` may run on it.
  void dispatch_async(std::shared_ptr<const Request> request, std::string remote,
                      std::function<void(Response)> done);

  /// For the stream's upgrade: the principal, or the response refusing it
  /// (401 without credentials, 403 for a foreign Origin).
  std::variant<Principal, Response> authorize_stream(const Request& request);
  /// True if the request may use the stream's path (for the session to route).
  static bool is_stream_target(const Request& request);

  const Router& router() const { return router_; }
  /// A problem response, logged like any other (for errors the session sees:
  /// 413 body too large, 431 headers too large).
  Response error_response(http::status status, const std::string& detail, unsigned version);

 private:
  Response run(const Request& request, const std::string& remote, RouteMatch match,
               std::string path, std::map<std::string, std::string> query, std::string& actor);
  bool origin_allowed(const Request& request) const;
  void log(const Request& request, const Response& response, const std::string& user,
           const std::string& remote, double seconds);

  Router router_;
  Authenticator& auth_;
  db::AccessStore& access_;
  std::unique_ptr<StaticFiles> static_files_;
  RequestMetrics& metrics_;
  std::vector<std::string> allowed_origins_;
  /// "http", or "https" behind the TLS listener: the server's own origin.
  std::string served_scheme_;
  boost::asio::thread_pool slow_pool_;
};

}  // namespace pickcell::server
