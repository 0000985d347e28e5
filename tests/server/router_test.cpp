// The route table and URL decoding, without a server (the login limiter:
// auth_hardening_test.cpp).

#include "pickcell/server/http/router.hpp"

#include <gtest/gtest.h>

#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {
namespace {

Router table() {
  Router router;
  auto ok = [](RequestContext&) { return Response{}; };
  router.add({http::verb::get, "/api/v1/recipes", Right::kRead, ok});
  router.add({http::verb::get, "/api/v1/recipes/{id}", Right::kRead, ok});
  router.add({http::verb::put, "/api/v1/recipes/{id}", Right::kEditRecipes, ok});
  router.add({http::verb::get, "/api/v1/recipes/{id}/versions", Right::kRead, ok});
  return router;
}

TEST(Router, MatchesPatternsAndCollectsParameters) {
  const Router router = table();
  const RouteMatch m = router.match(http::verb::put, "/api/v1/recipes/7");
  ASSERT_TRUE(m.route);
  EXPECT_EQ(m.route->pattern, "/api/v1/recipes/{id}");
  EXPECT_EQ(m.params.at("id"), "7");
  EXPECT_EQ(router.match(http::verb::get, "/api/v1/recipes/7/versions").params.at("id"), "7");
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/recipes/").allowed.empty());
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/recipes/7/x").allowed.empty());
}

TEST(Router, ParametersAreNamedByTheRouteThatMatchedTheMethod) {
  Router router;
  auto ok = [](RequestContext&) { return Response{}; };
  router.add({http::verb::get, "/api/v1/x/{name}", Right::kRead, ok});
  router.add({http::verb::put, "/api/v1/x/{id}/", Right::kRead, ok});
  router.add({http::verb::put, "/api/v1/x/{id}", Right::kRead, ok});
  const RouteMatch m = router.match(http::verb::put, "/api/v1/x/%7Bid%7D");
  ASSERT_TRUE(m.route);
  EXPECT_EQ(m.route->pattern, "/api/v1/x/{id}");
  EXPECT_EQ(m.params, (std::map<std::string, std::string>{{"id", "%7Bid%7D"}}));
  // A literal segment is compared whole, and "{}" is a literal, not a parameter.
  router.add({http::verb::get, "/api/v1/y/{}", Right::kRead, ok});
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/y/{}").route);
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/y/z").allowed.empty());
  // An empty segment never fills a parameter.
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/x/").allowed.empty());
}

TEST(Router, AKnownPathWithAnotherMethodListsTheAllowedOnes) {
  const RouteMatch m = table().match(http::verb::delete_, "/api/v1/recipes/7");
  EXPECT_FALSE(m.route);
  EXPECT_EQ(m.allowed, (std::vector<http::verb>{http::verb::get, http::verb::put}));
}

TEST(Router, TargetsAreDecodedAndBadEscapesRefused) {
  std::string path;
  std::map<std::string, std::string> query;
  split_target("/api/v1/recipes/belly%2Dflat?recipe=a+b&outcome=FL&x", path, query);
  EXPECT_EQ(path, "/api/v1/recipes/belly-flat");
  EXPECT_EQ(query.at("recipe"), "a b");
  EXPECT_EQ(query.at("outcome"), "FL");
  EXPECT_EQ(query.at("x"), "");
  EXPECT_EQ(url_decode("%2e%2E/"), "../");
  EXPECT_THROW(url_decode("%4"), ApiError);
  EXPECT_THROW(url_decode("%zz"), ApiError);
}

}  // namespace
}  // namespace pickcell::server
