// The food cell's commands (vision, deform, calibrate), run as an engineer would.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_run.hpp"
#include "core/food/food_images.hpp"
#include "food_test_constants.hpp"
#include "pickcell/drivers/file/grey_image_file.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using pickcell::test::kDeg;
using test::CliRun;
using ::testing::HasSubstr;

class VisionCli : public test::TempDirTest {};

TEST_F(VisionCli, PrintsEachProductsVectorsAsJson) {
  // Two fish portions at 2 px/mm (the default scale), one cut by the border.
  const Polygon2 fish = food::product_outline(food::FoodProduct::kTrapezoid,
                                              food::standard_dims(food::FoodProduct::kTrapezoid));
  cv::Mat grey = food::test::light_table();
  food::test::fill(grey, food::test::placed(fish, 2000.0, {250, 220}, 120 * kDeg), 80);
  food::test::fill(grey, food::test::placed(fish, 2000.0, {610, 300}, 10 * kDeg), 80);
  food::test::add_noise(grey, 6.0, 4);
  const auto image = file("fish.png");
  file::write_png(image, grey);

  const CliRun r =
      test::run_cli("vision --image " + image.string() + " --product trapezoid --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["thresholds"].size(), 2u);
  EXPECT_LT(j["thresholds"][0].get<int>(), 80);
  EXPECT_GT(j["thresholds"][1].get<int>(), 80);
  ASSERT_EQ(j["products"].size(), 2u);
  int whole = 0;
  for (const auto& p : j["products"]) {
    if (p["touches_border"].get<bool>()) continue;
    ++whole;
    // Towards the narrow end: 120° from +x towards +y (image y down).
    EXPECT_NEAR(p["axis_deg"].get<double>(), 120.0, 1.0);
    // The first finger sits at the model's angle from the inertia vector.
    const double finger_deg =
        food::grasp_finger_angle_rad(food::FoodProduct::kTrapezoid) * 180.0 / M_PI;
    EXPECT_NEAR(p["grasp_deg"].get<double>(), 120.0 + finger_deg, 1.0);
    EXPECT_GT(p["area_px"].get<double>(), 0.9 * food::polygon_area(fish) * 4e6);
    for (const char* key : {"centroid_px", "grasp_px"}) ASSERT_EQ(p[key].size(), 2u) << key;
  }
  EXPECT_EQ(whole, 1);
}

TEST_F(VisionCli, GivenBoundsAreUsedAndReported) {
  cv::Mat grey = food::test::light_table(320, 240);
  const CliRun r = test::run_cli("vision --image " + [&] {
    const auto image = file("empty.png");
    file::write_png(image, grey);
    return image.string();
  }() + " --product burger --lower 10 --upper 90 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["thresholds"], nlohmann::json::array({10, 90}));
  EXPECT_TRUE(j["products"].empty());
}

TEST_F(VisionCli, BadImagesAndOptionsExitWithTwo) {
  std::ofstream(file("junk.png")) << "not a png at all";
  cv::Mat deep(40, 40, CV_16UC1, cv::Scalar(1000));
  cv::imwrite(file("deep.png").string(), deep);
  cv::Mat grey = food::test::light_table(64, 48);
  file::write_png(file("flat.png"), grey);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--image " + file("missing.png").string() + " --product burger", "cannot read"},
      {"--image " + file("junk.png").string() + " --product burger", "not an image"},
      {"--image " + file("deep.png").string() + " --product burger", "8-bit"},
      {"--image " + file("flat.png").string() + " --product burger", "no product mode"},
      {"--image " + file("flat.png").string() + " --product haddock", "unknown product"},
      {"--image " + file("flat.png").string() + " --product burger --lower 10", "both"},
      {"--image " + file("flat.png").string() + " --product burger --lower 90 --upper 10",
       "lower <= upper"},
      {"--image " + file("flat.png").string() + " --product burger --lower 300 --upper 400", ""},
  };
  for (const auto& [args, says] : cases) {
    const CliRun r = test::run_cli("vision " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(says)) << args;
  }
}

}  // namespace
}  // namespace pickcell

namespace pickcell {
namespace {

TEST(DeformCli, PrintsTheTrapezoidsMomentCurve) {
  const test::CliRun r = test::run_cli(
      "deform --product trapezoid --vary b1 --from -0.10 --to 0.10 --steps 21 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["points"].size(), 21u);
  const auto& mid = j["points"][10];
  EXPECT_EQ(mid["deviation"], 0.0);
  EXPECT_NEAR(mid["moment_nm"].get<double>(), 0.0, 1e-9);
  EXPECT_TRUE(mid["feasible"].get<bool>());
  ASSERT_EQ(mid["fingers"].size(), 3u);
  EXPECT_LT(j["points"][0]["moment_nm"].get<double>() * j["points"][20]["moment_nm"].get<double>(),
            0.0);
}

TEST(DeformCli, RefusesWhatIsNotACurve) {
  for (const char* args :
       {"--product burger --vary b1", "--product burger --vary minor --from 0.2 --to 0.1",
        "--product burger --vary minor --steps 1", "--product haddock --vary minor",
        "--product trapezoid --vary minor --from -0.9"}) {
    const test::CliRun r = test::run_cli(std::string("deform ") + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("pickcell deform:"), std::string::npos) << args;
  }
}

}  // namespace
}  // namespace pickcell

namespace pickcell {
namespace {

class CalibrateCli : public test::TempDirTest {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(file(name)) << text;
    return file(name).string();
  }
};

TEST_F(CalibrateCli, FitsTheBeltPlaneAndReportsResidualsInMm) {
  // A camera at 0.5 mm per pixel, the belt frame's origin at pixel (100, 50),
  // x along the image's rows: marks on a 3 × 3 grid, one measured 1 mm off.
  std::string csv = "# marks on the belt\nu_px,v_px,x_mm,y_mm\n";
  for (int u : {100, 300, 500})
    for (int v : {50, 250, 450}) {
      const double off = (u == 300 && v == 250) ? 1.0 : 0.0;
      csv += std::to_string(u) + "," + std::to_string(v) + "," +
             std::to_string(0.5 * (u - 100) + off) + "," + std::to_string(0.5 * (v - 50)) + "\n";
    }
  const test::CliRun r = test::run_cli("calibrate --points " + write("marks.csv", csv) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["points"], 9);
  ASSERT_EQ(j["residuals_mm"].size(), 9u);
  EXPECT_GT(j["max_mm"].get<double>(), 0.3);
  EXPECT_LT(j["max_mm"].get<double>(), 1.0);
  // Pixel (100, 50) lands near the belt's origin, in metres.
  const auto& H = j["H_belt_image"];
  const double w = H[2][0].get<double>() * 100 + H[2][1].get<double>() * 50 + H[2][2].get<double>();
  EXPECT_NEAR(
      (H[0][0].get<double>() * 100 + H[0][1].get<double>() * 50 + H[0][2].get<double>()) / w, 0.0,
      0.001);
}

TEST_F(CalibrateCli, BadFilesExitWithTwoAndSayWhere) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"u,v,x,y\n1,2,3,4\n", "header"},
      {"u_px,v_px,x_mm,y_mm\n1,2,3\n", ":2: a mark has 4 numbers"},
      {"u_px,v_px,x_mm,y_mm\n1,2,3,abc\n", ":2: \"abc\" is not a number"},
      {"u_px,v_px,x_mm,y_mm\n1,2,3,nan\n", "not a number"},
      {"u_px,v_px,x_mm,y_mm\n0,0,0,0\n1,0,1,0\n0,1,0,1\n", "at least 4"},
      {"u_px,v_px,x_mm,y_mm\n0,0,0,0\n1,1,1,1\n2,2,2,2\n3,3,3,3\n", "on a line"},
      {"u_px,v_px,x_mm,y_mm\n\xff\xfe,1,2,3\n", "UTF-8"},
      {"", "no header"},
  };
  int i = 0;
  for (const auto& [text, says] : cases) {
    const std::string path = write("bad" + std::to_string(i++) + ".csv", text);
    const test::CliRun r = test::run_cli("calibrate --points " + path);
    EXPECT_EQ(r.exit_code, 2) << text << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(says)) << text;
  }
  const test::CliRun missing = test::run_cli("calibrate --points " + file("none.csv").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("cannot read"));
}

class FoodSimCli : public test::TempDirTest {};

TEST_F(FoodSimCli, PrintsTheBatchsCountsAsJsonTheSameForTheSameSeed) {
  const std::string command =
      "sim --recipe burger-belt-one --trials 200 --seed 4 --speed max --json";
  const CliRun r = test::run_cli(command);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["kind"], "food");
  EXPECT_EQ(j["trials"], 200);
  // The food outcomes are the meat and PCB cells' classes: a product the
  // presence sensor misses after the lift is FL.
  EXPECT_FALSE(j["outcomes"].contains("F"));
  EXPECT_EQ(j["grasp"], "fixed");
  const int picked = j["outcomes"]["S"].get<int>() + j["outcomes"]["FL"].get<int>();
  EXPECT_EQ(picked + j["rejected"].get<int>() + j["missed"].get<int>(), 200);
  // The rejections' breakdown: size, an infeasible planned grasp, risk.
  EXPECT_EQ(j["rejected"].get<int>(), j["rejected_size"].get<int>() +
                                          j["rejected_infeasible"].get<int>() +
                                          j["rejected_risk"].get<int>());
  EXPECT_GT(j["products_per_min"].get<double>(), 0.0);
  EXPECT_GT(j["comms_share"].get<double>(), 0.0);
  EXPECT_LT(j["comms_share"].get<double>(), 1.0);
  EXPECT_EQ(test::run_cli(command).output, r.output);
}

TEST_F(FoodSimCli, APrimitiveLevelSpendsMoreOfTheCycleOnTheLink) {
  const auto share = [](const std::string& recipe) {
    const CliRun r = test::run_cli("sim --recipe " + recipe + " --trials 100 --seed 1 --json");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output)["comms_share"].get<double>();
  };
  const double primitive = share("burger-belt-one-primitive");
  const double intermediate = share("burger-belt-one-intermediate");
  const double operational = share("burger-belt-one");
  EXPECT_GT(primitive, intermediate);
  EXPECT_GT(intermediate, operational);
}

TEST_F(FoodSimCli, ABadFoodRecipeFileExitsWith2AndNamesTheField) {
  const auto path = file("bad.json");
  std::ofstream(path) << R"({"name": "x", "tool": "three_finger", "station": "belt",
                            "food": {"product": "burger", "level": "val"}})";
  const CliRun r = test::run_cli("sim --recipe " + path.string() + " --trials 5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("level"));
  const CliRun adaptive_file = [&] {
    const auto adaptive = file("adaptive.json");
    std::ofstream(adaptive) << R"({"name": "y", "tool": "three_finger", "station": "belt",
                                  "food": {"grasp": "adaptive"}})";
    return test::run_cli("sim --recipe " + adaptive.string() + " --trials 5 --json");
  }();
  EXPECT_EQ(adaptive_file.exit_code, 0) << adaptive_file.output;
  EXPECT_EQ(nlohmann::json::parse(adaptive_file.output)["grasp"], "adaptive");
  const CliRun other_grasp = [&] {
    const auto other = file("other.json");
    std::ofstream(other) << R"({"name": "z", "tool": "three_finger", "station": "belt",
                               "food": {"grasp": "wiggle"}})";
    return test::run_cli("sim --recipe " + other.string() + " --trials 5");
  }();
  EXPECT_EQ(other_grasp.exit_code, 2);
  EXPECT_THAT(other_grasp.output, HasSubstr("grasp"));
}

// --grasp runs a food recipe with the other grasp: on burgers 10% narrow the
// adaptive one fails fewer (the batch's own tests say by how much).
TEST_F(FoodSimCli, TheGraspOverrideRunsTheOtherGraspOnAFoodRecipe) {
  const auto run = [](const std::string& grasp) {
    const CliRun r = test::run_cli(
        "sim --recipe burger-belt-adaptive --trials 300 --seed 1 --width-offset -0.10 --json "
        "--grasp " +
        grasp);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  const auto fixed = run("fixed"), adaptive = run("adaptive");
  EXPECT_EQ(fixed["grasp"], "fixed");
  EXPECT_EQ(adaptive["grasp"], "adaptive");
  // The recipe's 12% limit rejects the same products for either grasp (the
  // size is measured before the grasp is planned).
  EXPECT_EQ(adaptive["rejected_size"], fixed["rejected_size"]);
  EXPECT_LT(adaptive["outcomes"]["FL"].get<int>(), fixed["outcomes"]["FL"].get<int>());
  // --reject-size 0 picks them all; the size limit is the recipe's otherwise.
  const CliRun none = test::run_cli(
      "sim --recipe burger-belt-adaptive --trials 300 --seed 1 --width-offset -0.10 --json "
      "--reject-size 0");
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_EQ(nlohmann::json::parse(none.output)["rejected_size"], 0);
  EXPECT_GT(adaptive["rejected_size"].get<int>(), 0);
  EXPECT_EQ(adaptive["reject_size_deviation"], 0.12);
  EXPECT_EQ(test::run_cli("sim --recipe burger-belt-one --trials 5 --grasp wiggle").exit_code, 2);
  EXPECT_EQ(test::run_cli("sim --recipe burger-belt-one --trials 5 --reject-size 2").exit_code, 2);
  EXPECT_EQ(test::run_cli("sim --recipe pcb-l1-belt-haptic --trials 1 --grasp fixed").exit_code, 2);
}

}  // namespace
}  // namespace pickcell
