// Users, API tokens and the audit log: the admin role only.

#include "pickcell/core/errors.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

json user_json(const db::User& u) {
  return {{"id", u.id},
          {"username", u.name},
          {"role", std::string(db::to_string(u.role))},
          {"locked", u.locked},
          {"created_utc", u.created_utc},
          {"changed_utc", u.changed_utc}};
}

json token_json(const db::ApiToken& t) {
  return {{"id", t.id},
          {"name", t.name},
          {"role", std::string(db::to_string(t.role))},
          {"created_utc", t.created_utc},
          {"revoked_utc", t.revoked_utc.empty() ? json() : json(t.revoked_utc)}};
}

}  // namespace

void add_admin_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add({http::verb::get, base + "/users", Right::kAdminister, [&s](RequestContext& c) {
                json out = json::array();
                for (const auto& u : s.access.users()) out.push_back(user_json(u));
                return json_response(http::status::ok, {{"users", out}}, c.request);
              }});
  router.add({http::verb::post, base + "/users", Right::kAdminister,
              [&s](RequestContext& c) {
                const json body = json_body(c);
                const std::string name = string_field(body, "username");
                c.audit_target = name;
                const db::User user =
                    s.access.add_user(name, string_field(body, "password"),
                                      db::role_from_string(string_field(body, "role")));
                return created(http::status::created, user_json(user), c.request,
                               std::string(kApiBase) + "/users/" + name);
              },
              /*slow=*/true});
  router.add(
      {http::verb::put, base + "/users/{name}", Right::kAdminister,
       [&s](RequestContext& c) {
         const std::string name = c.param("name");
         c.audit_target = name;
         const json body = json_body(c);
         for (const auto& [key, value] : body.items()) {
           if (key != "role" && key != "locked" && key != "password")
             throw ApiError(http::status::bad_request, "unknown field \"" + key + "\"", "/" + key);
         }
         if (body.contains("locked") && !body["locked"].is_boolean())
           throw ApiError(http::status::bad_request, "\"locked\" must be true or false", "/locked");
         // Every field is read before anything is written, and the store
         // writes them in one transaction: a bad password changes no role.
         db::UserUpdate update;
         if (body.contains("role")) update.role = db::role_from_string(string_field(body, "role"));
         if (body.contains("locked")) update.locked = body["locked"].get<bool>();
         if (body.contains("password")) update.password = string_field(body, "password");
         // NotFound (404), InvalidInput (400), or StateError (409) for the last admin.
         const db::User user = s.access.update_user(name, update);
         return json_response(http::status::ok, user_json(user), c.request);
       },
       /*slow=*/true});
  router.add(
      {http::verb::delete_, base + "/users/{name}", Right::kAdminister, [&s](RequestContext& c) {
         const std::string name = c.param("name");
         c.audit_target = name;
         if (c.principal && c.principal->name == name &&
             c.principal->via == Principal::Via::kSession) {
           throw StateError("you cannot delete the user you are logged in as");
         }
         s.access.remove_user(name);
         return no_content_response(c.request);
       }});
  router.add({http::verb::get, base + "/tokens", Right::kAdminister, [&s](RequestContext& c) {
                json out = json::array();
                for (const auto& t : s.access.tokens()) out.push_back(token_json(t));
                return json_response(http::status::ok, {{"tokens", out}}, c.request);
              }});
  router.add({http::verb::post, base + "/tokens", Right::kAdminister, [&s](RequestContext& c) {
                const json body = json_body(c);
                const std::string name = string_field(body, "name");
                c.audit_target = name;
                const auto [token, secret] =
                    s.access.create_token(name, db::role_from_string(string_field(body, "role")));
                json out = token_json(token);
                out["token"] = secret;
                return created(http::status::created, out, c.request,
                               std::string(kApiBase) + "/tokens/" + name);
              }});
  router.add(
      {http::verb::delete_, base + "/tokens/{name}", Right::kAdminister, [&s](RequestContext& c) {
         c.audit_target = c.param("name");
         s.access.revoke_token(c.param("name"));
         return no_content_response(c.request);
       }});
  router.add(
      {http::verb::get, base + "/audit", Right::kAdminister, [&s](RequestContext& c) {
         std::optional<std::int64_t> before;
         if (c.query.count("before")) before = id_param(c.query.at("before"), "before");
         int limit = 100;
         if (c.query.count("limit"))
           limit = static_cast<int>(
               std::min<std::int64_t>(1000, id_param(c.query.at("limit"), "limit")));
         json out = json::array();
         const auto entries = s.access.audit_log(before, limit);
         for (const auto& e : entries) {
           out.push_back({{"id", e.id},
                          {"at_utc", e.at_utc},
                          {"actor", e.actor},
                          {"action", e.action},
                          {"target", e.target},
                          {"remote", e.remote},
                          {"result", e.result}});
         }
         json next;
         if (static_cast<int>(entries.size()) == limit && !entries.empty())
           next = std::string(kApiBase) + "/audit?before=" + std::to_string(entries.back().id) +
                  "&limit=" + std::to_string(limit);
         return json_response(http::status::ok, {{"entries", out}, {"next", next}}, c.request);
       }});
}

}  // namespace pickcell::server
