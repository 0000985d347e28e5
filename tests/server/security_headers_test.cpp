// Every answer on the wire, page or API, success or error, carries the
// security headers; and the console needs nothing the CSP forbids.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "server_fixture.hpp"

namespace pickcell {
namespace {

using test::http::verb;
using ::testing::HasSubstr;
using ::testing::Not;

class SecurityHeaders : public test::ServerTest {};

TEST_F(SecurityHeaders, OnPagesApiAnswersAndErrors) {
  test::HttpClient client(port());
  const std::vector<std::pair<std::string, int>> cases = {
      {"/", 200},                  // the console's page
      {"/css/console.css", 200},   // a static file
      {"/api/v1/health", 200},     // an API answer
      {"/api/v1/trials", 401},     // an API error
      {"/nothing-here.html", 404}  // a static miss
  };
  for (const auto& [target, status] : cases) {
    const auto response = client.send(verb::get, target);
    EXPECT_EQ(response.result_int(), status) << target;
    const std::string csp(response["Content-Security-Policy"]);
    EXPECT_THAT(csp, HasSubstr("default-src 'self'")) << target;
    EXPECT_THAT(csp, HasSubstr("frame-ancestors 'none'")) << target;
    EXPECT_THAT(csp, Not(HasSubstr("unsafe"))) << target;
    EXPECT_EQ(response["X-Frame-Options"], "DENY") << target;
    EXPECT_EQ(response["X-Content-Type-Options"], "nosniff") << target;
    EXPECT_EQ(response["Referrer-Policy"], "same-origin") << target;
  }
}

/// The CSP allows no inline script or style: the page must not have any.
TEST(ConsoleUnderCsp, ThePageHasNoInlineScriptStyleOrHandler) {
  std::ifstream in(std::filesystem::path(PICKCELL_SOURCE_DIR) / "web" / "public" / "index.html");
  ASSERT_TRUE(in);
  std::stringstream page;
  page << in.rdbuf();
  const std::string html = page.str();
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script(?![^>]*\bsrc=)[^>]*>)")));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<style\b)")));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(\s(style|on[a-z]+)\s*=)")));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(javascript:)")));
}

}  // namespace
}  // namespace pickcell
