#include "pickcell/server/http/request_dispatcher.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <chrono>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {
namespace {

constexpr std::string_view kApiPrefix = "/api/";
constexpr std::string_view kStreamPath = "/api/v1/stream";

bool mutating(http::verb method) {
  return method == http::verb::post || method == http::verb::put || method == http::verb::delete_ ||
         method == http::verb::patch;
}

std::string allow_header(const std::vector<http::verb>& methods) {
  std::string out;
  for (http::verb m : methods) {
    if (!out.empty()) out += ", ";
    out += std::string(http::to_string(m));
  }
  return out;
}

/// The problem document for whatever a handler threw.
Response error_response_for(std::exception_ptr error, const Request& request) {
  const unsigned v = request.version();
  const bool keep = request.keep_alive();
  try {
    std::rethrow_exception(error);
  } catch (const ApiError& e) {
    Response r = problem_response(e.status(), e.what(), e.pointer(), v, keep);
    for (const auto& [name, value] : e.headers()) r.set(name, value);
    return r;
  } catch (const InvalidInput& e) {
    return problem_response(http::status::bad_request, e.what(), e.field(), v, keep);
  } catch (const NotFound& e) {
    return problem_response(http::status::not_found, e.what(), "", v, keep);
  } catch (const StateError& e) {
    return problem_response(http::status::conflict, e.what(), "", v, keep);
  } catch (const IoError& e) {
    spdlog::error("storage error: {}", e.what());
    return problem_response(http::status::service_unavailable, e.what(), "", v, keep);
  } catch (const nlohmann::json::exception& e) {
    // A handler reading a field of the wrong type.
    return problem_response(http::status::bad_request, e.what(), "", v, keep);
  } catch (const std::exception& e) {
    spdlog::error("internal error on {} {}: {}", std::string(request.method_string()),
                  std::string(request.target()), e.what());
    return problem_response(http::status::internal_server_error, "internal error", "", v, keep);
  }
}

}  // namespace

RequestDispatcher::RequestDispatcher(Router router, Authenticator& auth, db::AccessStore& access,
                                     std::unique_ptr<StaticFiles> static_files,
                                     RequestMetrics& metrics,
                                     std::vector<std::string> allowed_origins, int slow_threads)
    : router_(std::move(router)),
      auth_(auth),
      access_(access),
      static_files_(std::move(static_files)),
      metrics_(metrics),
      allowed_origins_(std::move(allowed_origins)),
      slow_pool_(static_cast<std::size_t>(std::max(1, slow_threads))) {}

RequestDispatcher::~RequestDispatcher() { slow_pool_.join(); }

bool RequestDispatcher::is_stream_target(const Request& request) {
  const std::string_view target = request.target();
  return target.substr(0, kStreamPath.size()) == kStreamPath &&
         (target.size() == kStreamPath.size() || target[kStreamPath.size()] == '?');
}

Response RequestDispatcher::dispatch(const Request& request, const std::string& remote) {
  const auto start = std::chrono::steady_clock::now();
  std::string path;
  std::map<std::string, std::string> query;
  Response response;
  std::string user = "-";
  try {
    split_target(request.target(), path, query);
    if (path.substr(0, kApiPrefix.size()) == kApiPrefix) {
      response = run(request, remote, router_.match(request.method(), path), path, query, user);
    } else {
      if (request.method() != http::verb::get && request.method() != http::verb::head) {
        throw ApiError(http::status::method_not_allowed, "static files are read with GET or HEAD")
            .with_header("Allow", "GET, HEAD");
      }
      std::optional<Response> file;
      if (static_files_) file = static_files_->serve(request, path);
      if (!file) throw ApiError(http::status::not_found, "no such page: " + path);
      response = std::move(*file);
    }
  } catch (...) {
    response = error_response_for(std::current_exception(), request);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  log(request, response, user, remote, seconds);
  return response;
}

Response RequestDispatcher::run(const Request& request, const std::string& remote, RouteMatch match,
                                std::string path, std::map<std::string, std::string> query,
                                std::string& actor) {
  if (match.allowed.empty()) throw ApiError(http::status::not_found, "no such resource: " + path);
  if (!match.route) {
    throw ApiError(http::status::method_not_allowed,
                   std::string(request.method_string()) + " is not allowed on " + path)
        .with_header("Allow", allow_header(match.allowed));
  }
  const Route& route = *match.route;
  RequestContext context{request, path, std::move(query), std::move(match.params), {}, remote,
                         {},      {}};
  auto audit = [&](const std::string& result) {
    if (!mutating(request.method())) return;
    access_.audit({0, "", actor, std::string(request.method_string()) + " " + route.pattern,
                   context.audit_target.empty() ? path : context.audit_target, remote, result});
  };
  Response response;
  try {
    // Public routes see who asks too, when someone does (GET /session).
    context.principal = auth_.authenticate(request);
    if (route.right != Right::kPublic) {
      if (!context.principal) {
        throw ApiError(http::status::unauthorized,
                       "log in (POST /api/v1/login) or send Authorization: Bearer <token>")
            .with_header("WWW-Authenticate", "Bearer realm=\"pickcell\"");
      }
      actor = context.principal->name;
      if (!role_has(context.principal->role, route.right)) {
        throw ApiError(http::status::forbidden,
                       "the role " + std::string(db::to_string(context.principal->role)) +
                           " may not " + std::string(request.method_string()) + " " + path);
      }
      if (mutating(request.method()) && context.principal->via == Principal::Via::kSession) {
        const auto csrf = request.find(kCsrfHeader);
        if (csrf == request.end() || csrf->value() != context.principal->csrf)
          throw ApiError(http::status::forbidden, "missing or wrong X-CSRF-Token header");
      }
    }
    if ((request.method() == http::verb::post || request.method() == http::verb::put) &&
        !request.body().empty()) {
      const auto type = request.find(http::field::content_type);
      const std::string_view value = type == request.end() ? "" : type->value();
      if (value.substr(0, 16) != "application/json")
        throw ApiError(http::status::unsupported_media_type, "send the body as application/json");
    }
    response = route.handler(context);
    for (const auto& [name, value] : context.response_headers) response.set(name, value);
  } catch (...) {
    response = error_response_for(std::current_exception(), request);
    if (actor == "-" && !context.audit_target.empty()) actor = context.audit_target;
    audit(std::to_string(response.result_int()) + " " + std::string(response.reason()));
    return response;
  }
  if (context.principal) actor = context.principal->name;
  audit(std::to_string(response.result_int()) + " ok");
  return response;
}

void RequestDispatcher::dispatch_async(std::shared_ptr<const Request> request, std::string remote,
                                       std::function<void(Response)> done) {
  bool slow = false;
  try {
    std::string path;
    std::map<std::string, std::string> query;
    split_target(request->target(), path, query);
    const RouteMatch match = router_.match(request->method(), path);
    slow = match.route && match.route->slow;
  } catch (...) {
    // A malformed target: dispatch() answers it.
  }
  if (!slow) return done(dispatch(*request, remote));
  boost::asio::post(slow_pool_, [this, request = std::move(request), remote = std::move(remote),
                                 done = std::move(done)] { done(dispatch(*request, remote)); });
}

bool RequestDispatcher::origin_allowed(const Request& request) const {
  const auto origin = request.find(http::field::origin);
  if (origin == request.end()) return true;  // not a browser: nothing to check
  const std::string value(origin->value());
  const auto host = request.find(http::field::host);
  if (host != request.end()) {
    const std::string own(host->value());
    if (value == "http://" + own || value == "https://" + own) return true;
  }
  return std::find(allowed_origins_.begin(), allowed_origins_.end(), value) !=
         allowed_origins_.end();
}

std::variant<Principal, Response> RequestDispatcher::authorize_stream(const Request& request) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<Response> refusal;
  std::optional<Principal> principal;
  try {
    if (!origin_allowed(request))
      throw ApiError(http::status::forbidden, "the stream does not accept this Origin");
    std::string path;
    std::map<std::string, std::string> query;
    split_target(request.target(), path, query);
    principal = auth_.authenticate(request);
    if (!principal && query.count("token")) principal = auth_.authenticate_secret(query["token"]);
    if (!principal) throw ApiError(http::status::unauthorized, "the stream needs a login or token");
  } catch (...) {
    refusal = error_response_for(std::current_exception(), request);
  }
  Response logged =
      refusal ? *refusal : Response{http::status::switching_protocols, request.version()};
  log(request, logged, principal ? principal->name : "-", "",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (refusal) return std::move(*refusal);
  return *principal;
}

Response RequestDispatcher::error_response(http::status status, const std::string& detail,
                                           unsigned version) {
  Response response = problem_response(status, detail, "", version, false);
  metrics_.record("-", static_cast<int>(status), 0.0);
  spdlog::info("- - {} 0.0ms - ({})", static_cast<int>(status), detail);
  return response;
}

void RequestDispatcher::log(const Request& request, const Response& response,
                            const std::string& user, const std::string& remote, double seconds) {
  metrics_.record(std::string(request.method_string()), response.result_int(), seconds);
  // The query string may carry a token: only the path is logged.
  const std::string_view target = request.target();
  const std::string_view path = target.substr(0, target.find('?'));
  spdlog::info("{} {} {} {} {:.2f}ms {}", remote.empty() ? "-" : remote,
               std::string(request.method_string()), std::string(path), response.result_int(),
               seconds * 1e3, user);
}

}  // namespace pickcell::server
