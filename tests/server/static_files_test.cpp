// The web console's files: MIME types, caching, index.html, and nothing
// outside the root.

#include "pickcell/server/http/static_files.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "http_client.hpp"
#include "pickcell/core/errors.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using server::StaticFiles;
using test::http::field;
using test::http::verb;

class StaticFilesTest : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(file("root/js"));
    std::ofstream(file("root/index.html")) << "<h1>pickcell</h1>";
    std::ofstream(file("root/js/app.js")) << "console.log(1)";
    std::ofstream(file("root/style.css")) << "body{}";
    std::ofstream(file("secret.txt")) << "outside";
  }
  std::optional<server::Response> get(StaticFiles& files, const std::string& path,
                                      const test::Headers& headers = {}) {
    return files.serve(test::make_request(verb::get, path, "", headers), path);
  }
};

TEST_F(StaticFilesTest, ServesFilesWithTheirTypesAndIndexForFolders) {
  StaticFiles files(file("root"));
  const auto index = get(files, "/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->body(), "<h1>pickcell</h1>");
  EXPECT_EQ((*index)[field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ((*get(files, "/js/app.js"))[field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ((*get(files, "/style.css"))[field::content_type], "text/css; charset=utf-8");
  EXPECT_FALSE(get(files, "/missing.html"));
}

TEST_F(StaticFilesTest, AnswersNotModifiedToAMatchingEtagAndSeesChanges) {
  StaticFiles files(file("root"));
  const auto first = get(files, "/style.css");
  const std::string etag((*first)[field::etag]);
  ASSERT_FALSE(etag.empty());
  EXPECT_FALSE((*first)[field::last_modified].empty());
  const auto again = get(files, "/style.css", {{"If-None-Match", etag}});
  EXPECT_EQ(again->result(), test::http::status::not_modified);
  EXPECT_TRUE(again->body().empty());
  std::ofstream(file("root/style.css")) << "body{color:red}";
  const auto changed = get(files, "/style.css", {{"If-None-Match", etag}});
  EXPECT_EQ(changed->result(), test::http::status::ok);
  EXPECT_EQ(changed->body(), "body{color:red}");
}

TEST_F(StaticFilesTest, NothingOutsideTheRootIsServed) {
  StaticFiles files(file("root"));
  EXPECT_FALSE(get(files, "/../secret.txt"));
  EXPECT_FALSE(get(files, "/js/../../secret.txt"));
  EXPECT_FALSE(get(files, "/js/..//..//secret.txt"));
  fs::create_symlink(file("secret.txt"), file("root/link.txt"));
  EXPECT_FALSE(get(files, "/link.txt"));
  fs::create_directory_symlink(dir_, file("root/up"));
  EXPECT_FALSE(get(files, "/up/secret.txt"));
  EXPECT_THROW(StaticFiles(file("nope")), IoError);
  // A cached file swapped for a symlink that leads out is not served either.
  ASSERT_TRUE(get(files, "/style.css"));
  fs::remove(file("root/style.css"));
  fs::create_symlink(file("secret.txt"), file("root/style.css"));
  EXPECT_FALSE(get(files, "/style.css"));
}

}  // namespace
}  // namespace pickcell
