// Every route against every role: allowed, or 403 (401 without credentials).
// The expected rights are written out here, apart from the server's own table,
// and the OpenAPI document must list exactly the routed paths and methods.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "pickcell/server/api/api.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using test::http::verb;

const std::set<std::string> kAll = {"viewer", "mes", "operator", "engineer", "admin"};
const std::set<std::string> kRunners = {"mes", "operator", "engineer", "admin"};
const std::set<std::string> kRecoverers = {"operator", "engineer", "admin"};
const std::set<std::string> kEditors = {"engineer", "admin"};
const std::set<std::string> kAdmins = {"admin"};
const std::set<std::string> kPublic = {"public"};

/// "METHOD /pattern" → the roles that may call it.
const std::map<std::string, std::set<std::string>>& expected_rights() {
  static const std::map<std::string, std::set<std::string>> rights = {
      {"GET /api/v1/health", kPublic},
      {"GET /api/v1/openapi.json", kPublic},
      {"POST /api/v1/login", kPublic},
      {"GET /api/v1/metrics", kAll},
      {"POST /api/v1/logout", kAll},
      {"GET /api/v1/session", kPublic},
      {"GET /api/v1/cell", kAll},
      {"GET /api/v1/cell/food", kAll},
      {"GET /api/v1/cell/food/frame.png", kAll},
      {"POST /api/v1/cell/recipe", kRunners},
      {"POST /api/v1/cell/hold", kRunners},
      {"POST /api/v1/cell/resume", kRunners},
      {"POST /api/v1/cell/stop", kRunners},
      {"POST /api/v1/cell/abort", kRecoverers},
      {"POST /api/v1/cell/reset", kRecoverers},
      {"POST /api/v1/cycles", kRunners},
      {"GET /api/v1/cycles/{id}", kAll},
      {"GET /api/v1/recipes", kAll},
      {"POST /api/v1/recipes", kEditors},
      {"GET /api/v1/recipes/{id}", kAll},
      {"PUT /api/v1/recipes/{id}", kEditors},
      {"DELETE /api/v1/recipes/{id}", kEditors},
      {"GET /api/v1/recipes/{id}/versions", kAll},
      {"GET /api/v1/trials", kAll},
      {"GET /api/v1/trials/{id}", kAll},
      {"GET /api/v1/trials.csv", kAll},
      {"GET /api/v1/stats", kAll},
      {"GET /api/v1/stats/food/size-deviation", kAll},
      {"GET /api/v1/oee", kAll},
      {"GET /api/v1/packtags", kAll},
      {"GET /api/v1/users", kAdmins},
      {"POST /api/v1/users", kAdmins},
      {"PUT /api/v1/users/{name}", kAdmins},
      {"DELETE /api/v1/users/{name}", kAdmins},
      {"GET /api/v1/tokens", kAdmins},
      {"POST /api/v1/tokens", kAdmins},
      {"DELETE /api/v1/tokens/{name}", kAdmins},
      {"GET /api/v1/audit", kAdmins},
  };
  return rights;
}

std::string key(const server::Route& route) {
  return std::string(test::http::to_string(route.method)) + " " + route.pattern;
}

/// A concrete target: parameters name things that do not exist.
std::string target(const std::string& pattern) {
  std::string out = pattern;
  for (const auto& [param, value] : {std::pair{"{id}", "999999"}, {"{name}", "nobody"}}) {
    const auto at = out.find(param);
    if (at != std::string::npos) out.replace(at, std::string(param).size(), value);
  }
  return out;
}

class RoleMatrix : public test::ServerTest {};

TEST_F(RoleMatrix, EveryRouteIsAllowedOrForbiddenAsTheRolesSay) {
  std::set<std::string> routed;
  for (const server::Route& route : server_->router().routes()) {
    const std::string k = key(route);
    routed.insert(k);
    const auto expected = expected_rights().find(k);
    ASSERT_NE(expected, expected_rights().end()) << k << " has no row in the expected matrix";
    const bool is_public = expected->second.count("public") > 0;
    const int anonymous = call(route.method, target(route.pattern)).result_int();
    if (is_public) {
      EXPECT_NE(anonymous, 401) << k;
    } else {
      EXPECT_EQ(anonymous, 401) << k;
    }
    for (const std::string& role : kAll) {
      const int status =
          call(route.method, target(route.pattern), "", test::bearer(token_for(role))).result_int();
      const bool allowed = is_public || expected->second.count(role) > 0;
      if (allowed) {
        EXPECT_NE(status, 403) << role << " " << k;
        EXPECT_NE(status, 401) << role << " " << k;
        EXPECT_LT(status, 500) << role << " " << k;
      } else {
        EXPECT_EQ(status, 403) << role << " " << k;
      }
    }
  }
  for (const auto& [k, roles] : expected_rights())
    EXPECT_TRUE(routed.count(k)) << k << " is not routed";
}

TEST_F(RoleMatrix, ASessionIsItsCookieAndNeedsTheCsrfTokenOnEveryChange) {
  const std::string& cookie = admin_session_.cookie;
  for (const server::Route& route : server_->router().routes()) {
    if (expected_rights().at(key(route)).count("public")) continue;
    const bool mutating = route.method != test::http::verb::get;
    // The session's secret is no Bearer token, on any route.
    EXPECT_EQ(call(route.method, target(route.pattern), "", test::bearer(admin_session_.secret()))
                  .result_int(),
              401)
        << key(route);
    if (mutating) {
      EXPECT_EQ(call(route.method, target(route.pattern), "", {{"Cookie", cookie}}).result_int(),
                403)
          << key(route) << " without X-CSRF-Token";
      EXPECT_EQ(call(route.method, target(route.pattern), "",
                     {{"Cookie", cookie}, {"X-CSRF-Token", "not-the-token"}})
                    .result_int(),
                403)
          << key(route);
    }
  }
  // Nothing of it logged the admin out.
  EXPECT_EQ(call(test::http::verb::get, "/api/v1/users", "", {{"Cookie", cookie}}).result_int(),
            200);
}

TEST_F(RoleMatrix, TheOpenApiDocumentListsExactlyTheRoutes) {
  const auto response = call(verb::get, "/api/v1/openapi.json");
  ASSERT_EQ(response.result_int(), 200);
  const nlohmann::json doc = nlohmann::json::parse(response.body());
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  std::set<std::string> documented;
  for (const auto& [path, item] : doc["paths"].items()) {
    for (const auto& [method, operation] : item.items()) {
      std::string upper = method;
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      documented.insert(upper + " /api/v1" + path);
      EXPECT_TRUE(operation.contains("responses")) << path;
    }
  }
  std::set<std::string> routed;
  for (const server::Route& route : server_->router().routes()) routed.insert(key(route));
  EXPECT_EQ(documented, routed);
}

}  // namespace
}  // namespace pickcell
