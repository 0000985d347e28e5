// POST /login, POST /logout, GET /session.

#include "pickcell/server/api/api.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

void add_session_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add({http::verb::post, base + "/login", Right::kPublic,
              [&s](RequestContext& c) {
                const json body = json_body(c);
                const std::string name = string_field(body, "username");
                c.audit_target = name;
                const std::string password = string_field(body, "password");
                const NewSession session = s.auth.login(name, password, c.remote);
                const long ttl = static_cast<long>(s.session_ttl_s);
                c.response_headers.emplace_back(
                    "Set-Cookie", std::string(kSessionCookie) + "=" + session.id +
                                      "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" +
                                      std::to_string(ttl) + (s.secure_cookies ? "; Secure" : ""));
                // The cookie's secret stays in the cookie: script reads only the
                // CSRF token, which is worthless without the cookie.
                return json_response(http::status::ok,
                                     {{"csrf", session.csrf},
                                      {"user", session.user.name},
                                      {"role", std::string(db::to_string(session.user.role))},
                                      {"expires_in_s", ttl}},
                                     c.request);
              },
              /*slow=*/true});
  router.add({http::verb::post, base + "/logout", Right::kRead, [&s](RequestContext& c) {
                // Only a cookie names a session; an API token is revoked instead.
                if (const auto cookie = Authenticator::session_cookie(c.request))
                  s.auth.logout(*cookie);
                c.response_headers.emplace_back(
                    "Set-Cookie", std::string(kSessionCookie) +
                                      "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0" +
                                      (s.secure_cookies ? "; Secure" : ""));
                return no_content_response(c.request);
              }});
  // Public, so that a page can ask whether it is logged in without a 401.
  router.add({http::verb::get, base + "/session", Right::kPublic, [](RequestContext& c) {
                if (!c.principal) {
                  return json_response(http::status::ok, {{"authenticated", false}}, c.request);
                }
                const Principal& p = *c.principal;
                json rights = json::array();
                for (auto [right, name] : {std::pair{Right::kRead, "read"},
                                           {Right::kRunCycles, "run_cycles"},
                                           {Right::kRecover, "recover"},
                                           {Right::kEditRecipes, "edit_recipes"},
                                           {Right::kAdminister, "administer"}}) {
                  if (role_has(p.role, right)) rights.push_back(name);
                }
                json body = {{"authenticated", true},
                             {"user", p.name},
                             {"role", std::string(db::to_string(p.role))},
                             {"via", p.via == Principal::Via::kSession ? "session" : "token"},
                             {"rights", rights}};
                // A page reopened on a live session cookie needs its CSRF token
                // again; only same-origin script can read this answer.
                if (p.via == Principal::Via::kSession) body["csrf"] = p.csrf;
                return json_response(http::status::ok, body, c.request);
              }});
}

}  // namespace pickcell::server
