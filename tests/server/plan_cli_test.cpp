// Runs the real `pickcell` binary, as an engineer would.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using test::CliRun;
std::string sample(const std::string& name) {
  return (fs::path(PICKCELL_SOURCE_DIR) / "data" / "samples" / name).string();
}

class PlanCli : public test::TempDirTest {
 protected:
  std::string path(const std::string& name) const { return file(name).string(); }
};

TEST_F(PlanCli, JsonHasTheDocumentedFields) {
  const CliRun r =
      test::run_cli("plan --cloud " + sample("belly.pcd") + " --strategy rolling --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["strategy"], "rolling");
  EXPECT_EQ(j["points_used"], 20000);
  EXPECT_GT(j["timing_ms"]["total"].get<double>(), 0.0);
  for (const char* frame : {"approach", "grasp", "via", "lift"}) {
    EXPECT_EQ(j["frames"][frame]["position_m"].size(), 3u) << frame;
    EXPECT_EQ(j["frames"][frame]["quaternion_wxyz"].size(), 4u) << frame;
  }
  ASSERT_EQ(j["cups"].size(), 3u);
  for (const auto& cup : j["cups"]) {
    EXPECT_EQ(cup["center_m"].size(), 3u);
    EXPECT_EQ(cup["rim_m"].size(), 16u);
    EXPECT_TRUE(cup["contact_depth_m"].is_number());
  }
  EXPECT_GT(j["edge_m"].size(), 100u);
  EXPECT_LE(j["regret"]["total"].get<double>(), j["regret_initial"]["total"].get<double>());
  EXPECT_TRUE(j["regret"]["cups"].is_number());
  EXPECT_TRUE(j["regret"]["meat"].is_number());
}

TEST_F(PlanCli, FlatOnPlyWithSvgAndHumanOutput) {
  const CliRun r = test::run_cli("plan --cloud " + sample("l-piece.ply") +
                                 " --strategy flat --svg " + path("top.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("grasp"));
  EXPECT_THAT(r.output, HasSubstr(" mm"));
  std::ifstream svg(path("top.svg"));
  std::string text((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_THAT(text, HasSubstr("<svg"));
}

TEST_F(PlanCli, PclEdgeModelOnAsciiPcd) {
  const CliRun r =
      test::run_cli("plan --cloud " + sample("loin.pcd") + " --strategy rolling --edge pcl --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["points_used"], 8000);
}

TEST_F(PlanCli, BadInputsExitTwoWithAMessage) {
  std::ofstream(path("junk.pcd")) << "garbage";
  std::ofstream(path("few.pcd"))
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         "POINTS 2\nDATA ascii\n0 0 0\n0.1 0.2 0.3\n";
  std::ofstream(path("bad.json")) << R"({"gripper": {"spacing_m": 3.0}})";
  std::ofstream(path("broken.json")) << R"({"gripper": )";
  std::ofstream(path("cloud.txt")) << "1 2 3";
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {"plan --cloud " + path("missing.pcd"), "cannot open"},
      {"plan --cloud " + path("cloud.txt"), "unsupported cloud format"},
      {"plan --cloud " + path("junk.pcd"), "not a valid PCD"},
      {"plan --cloud " + path("few.pcd"), "2 valid points"},
      {"plan --cloud " + sample("belly.pcd") + " --recipe " + path("bad.json"),
       "gripper/spacing_m = 3"},
      {"plan --cloud " + sample("belly.pcd") + " --recipe " + path("broken.json"),
       "not valid JSON"},
      {"plan --cloud " + sample("belly.pcd") + " --strategy sideways", "sideways"},
      {"plan", "--cloud is required"},
  };
  for (const auto& c : cases) {
    const CliRun r = test::run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_THAT(r.output, ::testing::Not(HasSubstr("internal error"))) << c.args;
  }
}

}  // namespace
}  // namespace pickcell
