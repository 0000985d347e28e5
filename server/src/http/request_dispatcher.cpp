#include "pickcell/server/http/request_dispatcher.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cctype>
#include <chrono>
#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"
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

/// The request's method and path for a log line: escaped, and without the
/// query, which may carry a token.
std::string request_line(const Request& request) {
  const std::string_view target = request.target();
  return printable(request.method_string(), 16) + " " +
         printable(target.substr(0, target.find('?')));
}

/// The last resort: a 500 built without JSON, which nothing can make throw.
Response bare_internal_error(unsigned version) {
  Response response{http::status::internal_server_error, version};
  response.set(http::field::content_type, "application/problem+json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(false);
  response.body() = R"({"type":"about:blank","title":"Internal Server Error","status":500,)"
                    R"("detail":"internal error"})";
  response.prepare_payload();
  return response;
}

/// The problem document for whatever a handler threw. Our exceptions carry
/// messages written for clients; anything else is logged and answered with
/// words of our own, never the library's text.
Response error_response_for(std::exception_ptr error, const Request& request) {
  const unsigned v = request.version();
  const bool keep = request.keep_alive();
  try {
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
    } catch (const RecipeForAnotherCell& e) {
      return problem_response(http::status::conflict, e.what(), "", v, keep,
                              "urn:pickcell:problem:recipe-for-another-cell",
                              "Recipe is for another cell");
    } catch (const StateError& e) {
      return problem_response(http::status::conflict, e.what(), "", v, keep);
    } catch (const IoError& e) {
      spdlog::error("storage error: {}", printable(e.what(), 1024));
      return problem_response(http::status::service_unavailable, e.what(), "", v, keep);
    } catch (const nlohmann::json::exception& e) {
      // A handler reading a field of the wrong type.
      spdlog::warn("JSON error on {}: {}", request_line(request), printable(e.what(), 1024));
      return problem_response(http::status::bad_request,
                              "a field of the JSON body has the wrong type or is missing", "", v,
                              keep);
    } catch (const std::exception& e) {
      spdlog::error("internal error on {}: {}", request_line(request), printable(e.what(), 1024));
      return problem_response(http::status::internal_server_error, "internal error", "", v, keep);
    } catch (...) {
      spdlog::error("internal error on {}: an exception that is not a std::exception",
                    request_line(request));
      return problem_response(http::status::internal_server_error, "internal error", "", v, keep);
    }
  } catch (...) {
    // Building the answer failed too (out of memory, say).
    return bare_internal_error(v);
  }
}

/// An origin's parts, lower case, with the scheme's default port filled in.
struct Origin {
  std::string scheme;
  std::string host;
  std::string port;
  bool operator==(const Origin&) const = default;
};

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string default_port(const std::string& scheme) {
  if (scheme == "http" || scheme == "ws") return "80";
  if (scheme == "https" || scheme == "wss") return "443";
  return "";
}

/// "host[:port]" (a Host header, or an origin after its scheme), IPv6 in brackets.
std::optional<Origin> origin_of(std::string scheme, std::string_view authority) {
  if (authority.empty() || authority.find_first_of("/?#@ \t") != std::string_view::npos)
    return std::nullopt;
  std::string_view host = authority;
  std::string_view port;
  if (authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    host = authority.substr(0, close + 1);
    const std::string_view rest = authority.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return std::nullopt;
      port = rest.substr(1);
    }
  } else if (const std::size_t colon = authority.rfind(':'); colon != std::string_view::npos) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
  }
  if (host.empty()) return std::nullopt;
  std::string port_text(port);
  if (port_text.empty()) port_text = default_port(scheme);
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return Origin{std::move(scheme), lower(host), std::move(port_text)};
}

/// "scheme://host[:port]" (RFC 6454); nullopt for anything else ("null", paths).
std::optional<Origin> parse_origin(std::string_view text) {
  const std::size_t sep = text.find("://");
  if (sep == std::string_view::npos || sep == 0) return std::nullopt;
  return origin_of(lower(text.substr(0, sep)), text.substr(sep + 3));
}

}  // namespace

RequestDispatcher::RequestDispatcher(Router router, Authenticator& auth, db::AccessStore& access,
                                     std::unique_ptr<StaticFiles> static_files,
                                     RequestMetrics& metrics,
                                     std::vector<std::string> allowed_origins,
                                     std::string served_scheme, int slow_threads)
    : router_(std::move(router)),
      auth_(auth),
      access_(access),
      static_files_(std::move(static_files)),
      metrics_(metrics),
      allowed_origins_(std::move(allowed_origins)),
      served_scheme_(std::move(served_scheme)),
      slow_pool_(static_cast<std::size_t>(std::max(1, slow_threads))) {}

RequestDispatcher::~RequestDispatcher() { slow_pool_.join(); }

bool RequestDispatcher::is_stream_target(const Request& request) {
  const std::string_view target = request.target();
  return target.substr(0, kStreamPath.size()) == kStreamPath &&
         (target.size() == kStreamPath.size() || target[kStreamPath.size()] == '?');
}

// The function-try-block is the dispatcher's last resort: whatever escapes
// (a failing log or audit, an exception from building an answer) becomes a 500
// for this request alone.
Response RequestDispatcher::dispatch(const Request& request, const std::string& remote) try {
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
} catch (...) {
  spdlog::error("internal error on {}: the request failed outside its handler",
                request_line(request));
  return bare_internal_error(request.version());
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
    // Pages and their files are never slow: no need to route them. The
    // decoded path decides, as in dispatch(): "/%61pi/v1/login" is the login.
    if (path.substr(0, kApiPrefix.size()) == kApiPrefix) {
      const RouteMatch match = router_.match(request->method(), path);
      slow = match.route && match.route->slow;
    }
  } catch (...) {
    // A malformed target: dispatch() answers it.
  }
  if (!slow) return done(dispatch(*request, remote));
  boost::asio::post(slow_pool_, [this, request = std::move(request), remote = std::move(remote),
                                 done = std::move(done)] {
    // An exception escaping a pool thread would end the process.
    try {
      done(dispatch(*request, remote));
    } catch (...) {
      spdlog::error("internal error on {}: the answer could not be handed back",
                    request_line(*request));
    }
  });
}

bool RequestDispatcher::origin_allowed(const Request& request) const {
  const auto origin_field = request.find(http::field::origin);
  if (origin_field == request.end()) return true;  // not a browser: nothing to check
  const std::string_view value = origin_field->value();
  const std::optional<Origin> origin = parse_origin(value);
  // The server's own origin: scheme, host and port must all match; a page
  // served over another scheme is another origin.
  const auto host = request.find(http::field::host);
  if (origin && host != request.end() && origin_of(served_scheme_, host->value()) == origin)
    return true;
  for (const std::string& allowed : allowed_origins_) {
    if (allowed == value) return true;
    if (origin && parse_origin(allowed) == origin) return true;
  }
  return false;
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
  spdlog::info("- - {} 0.0ms - ({})", static_cast<int>(status), printable(detail));
  return response;
}

void RequestDispatcher::log(const Request& request, const Response& response,
                            const std::string& user, const std::string& remote, double seconds) {
  metrics_.record(std::string(request.method_string()), response.result_int(), seconds);
  // The query string may carry a token: only the path is logged, escaped.
  spdlog::info("{} {} {} {:.2f}ms {}", remote.empty() ? "-" : printable(remote, 64),
               request_line(request), response.result_int(), seconds * 1e3, printable(user, 64));
}

}  // namespace pickcell::server
