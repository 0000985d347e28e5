// The food cell over the API: its trials' documents carry the food section
// (and so does the MQTT trial record, built from the same document), the
// console's live view and camera frame, and the size-deviation statistics,
// with bad query parameters answered by a 400 problem document.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "pickcell/server/api/api.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;

class FoodCellServer : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.cell = {Tool::kThreeFinger, StationKind::kBelt};
  }
  /// Runs `trials` of the shipped burger recipe (a fresh food cell's database has it).
  void run(int trials) {
    const auto started = as_admin(verb::post, "/api/v1/cycles",
                                  json{{"recipe", "burger-belt-one"}, {"trials", trials}}.dump());
    ASSERT_EQ(started.result_int(), 202) << started.body();
    wait_for_state("Complete");
  }
  std::vector<json> food_trials() {
    const json page = json_of(as_admin(verb::get, "/api/v1/trials?kind=food&limit=1000"));
    std::vector<json> out;
    for (const json& row : page["trials"])
      out.push_back(json_of(as_admin(verb::get, "/api/v1/trials/" + row["id"].dump())));
    return out;
  }
};

class MeatCellServer : public test::ServerTest {};

TEST_F(FoodCellServer, TrialDocumentsCarryTheFoodSection) {
  run(12);
  const std::vector<json> trials = food_trials();
  ASSERT_EQ(trials.size(), 12u);
  for (const json& t : trials) {
    EXPECT_EQ(t["kind"], "food");
    ASSERT_TRUE(t.contains("food")) << t.dump();
    const json& f = t["food"];
    EXPECT_EQ(f["product"], "burger");
    EXPECT_EQ(t["outcome"], f["presence"].get<bool>() ? "S" : "FL");
    EXPECT_EQ(f["inertia"]["origin_m"].size(), 2u);
    EXPECT_TRUE(f["grasp_executed"]["angle_rad"].is_number());
    EXPECT_EQ(f["force_n"].size(), 2u);
    EXPECT_TRUE(f["moment_nm"].is_number());
    EXPECT_GE(f["risk_index"].get<double>(), 0.0);
    ASSERT_EQ(f["fingers"].size(), 3u);
    EXPECT_TRUE(f["fingers"][0]["d_r_m"].is_number());
    // Bounds where the trial's frame was rendered (at most 5 frames a second), else null.
    if (!f["thresholds"].is_null()) {
      ASSERT_EQ(f["thresholds"].size(), 2u);
      EXPECT_LT(f["thresholds"][0].get<int>(), f["thresholds"][1].get<int>());
    }
  }
  // The MQTT trial record is the same document without traces: it keeps the section.
  db::TrialStore store(config_.db);
  const auto detail = store.trial(trials.front()["id"].get<std::int64_t>());
  ASSERT_TRUE(detail);
  const json plant = server::trial_detail_json(*detail, false);
  EXPECT_EQ(plant["food"], trials.front()["food"]);
}

TEST_F(FoodCellServer, TheLiveViewShowsTheLatestFrameAndTheCounts) {
  EXPECT_EQ(as_admin(verb::get, "/api/v1/cell/food/frame.png").result_int(), 404);
  run(8);
  const json live = json_of(as_admin(verb::get, "/api/v1/cell/food"));
  EXPECT_EQ(live["counts"]["trials"], 8);
  EXPECT_EQ(live["counts"]["S"].get<int>() + live["counts"]["FL"].get<int>(), 8);
  EXPECT_TRUE(live["counts"]["missed"].is_number());
  EXPECT_GT(live["products_per_min"].get<double>(), 0.0);
  const json& frame = live["frame"];
  ASSERT_TRUE(frame.is_object()) << live.dump();
  EXPECT_FALSE(frame["products"].empty());
  EXPECT_TRUE(frame["current"]["inertia_px"].is_array());

  const auto png = as_admin(verb::get, "/api/v1/cell/food/frame.png");
  ASSERT_EQ(png.result_int(), 200);
  EXPECT_EQ(png[test::http::field::content_type], "image/png");
  const std::string& body = png.body();
  // Small enough for 5 frames a second to a browser over a plant network
  // (the full frame in colour was about 300 KB; this one is about 42 KB).
  EXPECT_LT(body.size(), 80'000u);
  std::printf("frame.png: %zu bytes\n", body.size());
  const cv::Mat image =
      cv::imdecode(std::vector<unsigned char>(body.begin(), body.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  // Half the frame's size: the console stretches it over the frame's box.
  const int cols = frame["cols"].get<int>(), rows = frame["rows"].get<int>();
  EXPECT_EQ(image.cols, (cols + 1) / 2);
  EXPECT_EQ(image.rows, (rows + 1) / 2);
  // The overlay lines up with what the vision found: the tinted pixels (green
  // well above red) cover the products' areas at a quarter of a pixel each,
  // and lie under each product's centroid.
  if (frame["thresholds"].is_null()) return;
  int tinted = 0;
  const auto is_tinted = [&](int x, int y) {
    const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
    return p[1] > p[2] + 40;
  };
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) tinted += is_tinted(x, y);
  double area_px = 0.0;
  for (const json& p : frame["products"]) {
    area_px += p["area_px"].get<double>();
    const int x = static_cast<int>(p["centroid_px"][0].get<double>() * image.cols / cols);
    const int y = static_cast<int>(p["centroid_px"][1].get<double>() * image.rows / rows);
    EXPECT_TRUE(is_tinted(x, y)) << "product at " << p["centroid_px"];
  }
  EXPECT_NEAR(tinted, area_px / 4.0, 0.1 * area_px / 4.0);
}

TEST_F(FoodCellServer, FailureAgainstSizeDeviationCountsEveryTrial) {
  run(15);
  const json stats =
      json_of(as_admin(verb::get, "/api/v1/stats/food/size-deviation?bin_width=0.02&max=0.1"));
  ASSERT_EQ(stats["bins"].size(), 5u);
  long trials = 0, failed = 0;
  for (const json& b : stats["bins"]) {
    trials += b["trials"].get<long>();
    failed += b["failed"].get<long>();
    EXPECT_LE(b["failed"].get<long>(), b["trials"].get<long>());
  }
  EXPECT_EQ(trials, 15);
  long fl = 0;
  for (const json& t : food_trials()) fl += t["outcome"] == "FL";
  EXPECT_EQ(failed, fl);
  EXPECT_TRUE(stats["bins"].back()["hi"].is_null());  // the last bin is open
}

TEST_F(FoodCellServer, BadStatsParametersAreProblems) {
  for (const std::string query : {"bin_width=0", "bin_width=abc", "bin_width=0.01x", "max=-1",
                                  "max=nan", "bin_width=1e400", "bin_width=0.001&max=1"}) {
    const auto r = as_admin(verb::get, "/api/v1/stats/food/size-deviation?" + query);
    EXPECT_EQ(r.result_int(), 400) << query;
    EXPECT_EQ(r[test::http::field::content_type], "application/problem+json") << query;
  }
  const json problem =
      json_of(as_admin(verb::get, "/api/v1/stats/food/size-deviation?bin_width=abc"));
  EXPECT_EQ(problem["pointer"], "/bin_width");
}

TEST_F(MeatCellServer, HasNoFoodLiveView) {
  const auto r = as_admin(verb::get, "/api/v1/cell/food");
  EXPECT_EQ(r.result_int(), 404);
  EXPECT_THAT(r.body(), HasSubstr("not a food cell"));
  // The stats route answers on any cell: no food rows, empty bins.
  const json stats = json_of(as_admin(verb::get, "/api/v1/stats/food/size-deviation"));
  for (const json& b : stats["bins"]) EXPECT_EQ(b["trials"], 0);
}

}  // namespace
}  // namespace pickcell
