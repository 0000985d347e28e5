#include "pickcell/drivers/sim/food/food_scene.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "../../food_test_constants.hpp"
#include "food_vision_truth.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::sim::food {
namespace {

using namespace pickcell::food;

using pickcell::test::kDeg;

TEST(FoodScene, PlacesTheTouchingShareInPairsAndTheRestApart) {
  const CameraView view;
  FoodSceneSpec spec;
  spec.products = 5;
  spec.touching_share = 0.4;  // two of five: one pair
  std::mt19937_64 rng(3);
  for (int k = 0; k < 10; ++k) {
    const FoodScene scene = make_food_scene(spec, view, rng);
    ASSERT_EQ(scene.items.size(), 5u);
    ASSERT_EQ(scene.touching.size(), 1u);
    for (std::size_t i = 0; i < scene.items.size(); ++i)
      for (std::size_t j = i + 1; j < scene.items.size(); ++j) {
        const bool pair = scene.touching[0] == std::pair<int, int>(int(i), int(j));
        EXPECT_EQ(outlines_overlap(belt_outline(scene.items[i]), belt_outline(scene.items[j])),
                  pair)
            << i << " " << j;
      }
  }
  spec.touching_share = 0.0;
  std::mt19937_64 again(3);
  EXPECT_TRUE(make_food_scene(spec, view, again).touching.empty());
}

TEST(FoodScene, ATouchingPairOverlapsByTheGivenFlattening) {
  std::mt19937_64 rng(5);
  FoodItem a = make_food_item(FoodProduct::kBurger, FoodSpread{}, rng);
  FoodItem b = make_food_item(FoodProduct::kBurger, FoodSpread{}, rng);
  b.angle_rad = 0.7;
  const Vec2 u(std::cos(2.0), std::sin(2.0));
  place_touching(a, b, u, 0.0);
  const Vec2 touching = b.at_m;
  EXPECT_TRUE(outlines_overlap(belt_outline(a), belt_outline(b)));
  b.at_m += 1e-4 * u;  // 0.1 mm further: apart
  EXPECT_FALSE(outlines_overlap(belt_outline(a), belt_outline(b)));
  place_touching(a, b, u, 0.002);
  EXPECT_NEAR((touching - b.at_m).norm(), 0.002, 2e-5);
  EXPECT_THROW(place_touching(a, b, Vec2(1, 1), 0.0), InvalidInput);
}

TEST(FoodScene, IsSeededAndRefusesWhatCannotBe) {
  const CameraView view;
  FoodSceneSpec spec;
  spec.touching_share = 1.0;
  std::mt19937_64 a(9), b(9);
  const FoodScene x = make_food_scene(spec, view, a), y = make_food_scene(spec, view, b);
  ASSERT_EQ(x.items.size(), y.items.size());
  for (std::size_t i = 0; i < x.items.size(); ++i) EXPECT_EQ(x.items[i].at_m, y.items[i].at_m);
  EXPECT_EQ(x.touching.size(), 2u);  // five products: two pairs and one alone
  spec.products = 40;
  EXPECT_THROW(make_food_scene(spec, view, a), InvalidInput);
  spec = {};
  spec.touching_share = 1.5;
  EXPECT_THROW(validate(spec), InvalidInput);
  spec = {};
  spec.touch_overlap_min_m = 0.004;
  spec.touch_overlap_max_m = 0.002;
  EXPECT_THROW(validate(spec), InvalidInput);
}

/// Rendered pairs touching at random orientations and headings, under both
/// lightings, one pair and one product apart per frame: the pair's region is
/// cut in two, each part within a few mm and degrees of its product; the
/// product apart is never cut.
TEST(FoodScene, TheVisionSplitsRenderedTouchingPairs) {
  const CameraView view;
  constexpr int kPairsPerCase = 15;
  int pairs = 0, split = 0, singles = 0, singles_split = 0;
  double worst_centroid_m = 0.0, worst_axis_rad = 0.0;
  for (Lighting lighting : {Lighting::kLightTable, Lighting::kFluorescentBelt}) {
    for (FoodProduct product : pickcell::test::kFoodProducts) {
      FoodSceneSpec spec;
      spec.product = product;
      spec.products = 3;
      spec.touching_share = 2.0 / 3.0;
      spec.clearance_m = 0.005;
      std::mt19937_64 rng(41 + static_cast<int>(product));
      VisionSettings settings;
      settings.product = product;
      settings.px_per_m = view.px_per_m;
      const ProductGrasp grasp = standard_grasp(product);
      int case_split = 0;
      for (int k = 0; k < kPairsPerCase; ++k) {
        const FoodScene scene = make_food_scene(spec, view, rng);
        ASSERT_EQ(scene.touching.size(), 1u);
        const cv::Mat grey = render_food_image(scene.items, lighting, view, 100 + k);
        const VisionResult found = find_products(grey, settings, grasp);
        ++pairs;
        ++singles;
        const auto [i, j] = scene.touching[0];
        const auto alone = test::error_of(scene.items[3 - i - j], view, found.products, 15.0);
        ASSERT_TRUE(alone) << to_string(lighting) << " " << to_string(product) << " " << k;
        if (alone->found->split) ++singles_split;
        const auto ea = test::error_of(scene.items[i], view, found.products, 60.0);
        const auto eb = test::error_of(scene.items[j], view, found.products, 60.0);
        if (!ea || !eb || ea->found == eb->found || !ea->found->split || !eb->found->split ||
            found.products.size() != 3)
          continue;
        ++split;
        ++case_split;
        for (const auto& e : {*ea, *eb}) {
          worst_centroid_m = std::max(worst_centroid_m, e.centroid_m.norm());
          worst_axis_rad = std::max(worst_axis_rad, std::abs(e.axis_rad));
          EXPECT_LT(e.centroid_m.norm(), 0.003) << to_string(lighting) << " " << to_string(product);
          EXPECT_LT(std::abs(e.axis_rad), 3.0 * kDeg)
              << to_string(lighting) << " " << to_string(product);
        }
      }
      std::printf("split %-12s %-15s %2d of %d pairs\n", std::string(to_string(lighting)).c_str(),
                  std::string(to_string(product)).c_str(), case_split, kPairsPerCase);
    }
  }
  std::printf(
      "split: %d of %d touching pairs into two products (worst part: %.2f mm, %.2f deg); "
      "%d of %d products lying apart split\n",
      split, pairs, worst_centroid_m * 1e3, worst_axis_rad / kDeg, singles_split, singles);
  EXPECT_EQ(singles_split, 0);
  EXPECT_GE(split, 0.95 * pairs);
}

}  // namespace
}  // namespace pickcell::sim::food
