#include "pickcell/core/food/product_split.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "../../food_test_constants.hpp"
#include "food_images.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::food {
namespace {

using test::fill;
using test::placed;

constexpr double kSplitPxPerM = 1500.0;
using pickcell::test::kDeg;

/// The axis difference, whatever the direction, in [0, π/2].
double axis_error(double a, double b) {
  const double d = std::abs(std::remainder(a - b, M_PI));
  return std::min(d, M_PI - d);
}

/// Whether two filled polygons share a pixel.
bool share_pixels(const Polygon2& a, const Polygon2& b, cv::Size size) {
  cv::Mat ma = cv::Mat::zeros(size, CV_8UC1), mb = cv::Mat::zeros(size, CV_8UC1);
  fill(ma, a, 255);
  fill(mb, b, 255);
  cv::Mat both;
  cv::bitwise_and(ma, mb, both);
  return cv::countNonZero(both) > 0;
}

/// `b`'s centre along `u` from `a_at` where the two first share no pixel,
/// less `overlap_px`: products pressed together.
Vec2 touching_at(const Polygon2& a_m, Vec2 a_at, double a_angle, const Polygon2& b_m,
                 double b_angle, Vec2 u, double overlap_px, cv::Size size) {
  const Polygon2 a = placed(a_m, kSplitPxPerM, a_at, a_angle);
  double together = 0.0, apart = 400.0;
  while (apart - together > 0.25) {
    const double mid = 0.5 * (together + apart);
    (share_pixels(a, placed(b_m, kSplitPxPerM, a_at + mid * u, b_angle), size) ? together : apart) =
        mid;
  }
  return a_at + (together - overlap_px) * u;
}

VisionSettings settings_for(FoodProduct product) {
  VisionSettings s;
  s.product = product;
  s.px_per_m = kSplitPxPerM;
  s.bounds = GreyBounds{0, 140};
  return s;
}

/// Pairs at random orientations and headings, pressed 1-4 px together: two
/// products, each at its own centre and axis. A pair pressed flat side to
/// flat side (two trapezoids' legs nearly parallel) has no neck to cut at:
/// it is reported unsplit, never as products measured wrong.
TEST(ProductSplit, CutsATouchingPairIntoItsTwoProducts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> turn(0.0, 2 * M_PI), press(1.0, 4.0);
  const cv::Size size(800, 640);
  int pairs = 0, split = 0;
  for (FoodProduct product : pickcell::test::kFoodProducts) {
    const Polygon2 outline = product_outline(product, standard_dims(product));
    const VisionSettings settings = settings_for(product);
    for (int k = 0; k < 12; ++k, ++pairs) {
      const double a_angle = turn(rng), b_angle = turn(rng), heading = turn(rng);
      const Vec2 a_at(400, 320), u(std::cos(heading), std::sin(heading));
      const Vec2 b_at = touching_at(outline, a_at, a_angle, outline, b_angle, u, press(rng), size);
      cv::Mat grey(size, CV_8UC1, cv::Scalar(215));
      fill(grey, placed(outline, kSplitPxPerM, a_at, a_angle), 70);
      fill(grey, placed(outline, kSplitPxPerM, b_at, b_angle), 70);
      test::add_noise(grey, 5.0, 3 + k);
      const VisionResult found = find_products(grey, settings, standard_grasp(product));
      if (found.products.empty()) {
        EXPECT_EQ(found.unsplit.size(), 1u) << to_string(product) << " " << k;
        continue;
      }
      ASSERT_EQ(found.products.size(), 2u) << to_string(product) << " " << k;
      ++split;
      for (const auto& [at, angle] : {std::pair{a_at, a_angle}, std::pair{b_at, b_angle}}) {
        const PlanarVector truth = inertia_vector(placed(outline, kSplitPxPerM, at, angle));
        const FoundProduct& p = (found.products[0].inertia_px.origin - truth.origin).norm() <
                                        (found.products[1].inertia_px.origin - truth.origin).norm()
                                    ? found.products[0]
                                    : found.products[1];
        EXPECT_TRUE(p.split);
        EXPECT_LT((p.inertia_px.origin - truth.origin).norm(), 0.002 * kSplitPxPerM)
            << to_string(product) << " " << k;
        EXPECT_LT(axis_error(p.inertia_px.angle_rad, truth.angle_rad), 2.0 * kDeg)
            << to_string(product) << " " << k;
      }
    }
  }
  std::printf("split %d of %d drawn touching pairs\n", split, pairs);
  EXPECT_GE(split, pairs - 2);
}

/// A filled mask of a polygon.
cv::Mat mask_of(const Polygon2& polygon, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  fill(m, polygon, 255);
  return m;
}

/// The cut is the boundary between the two products: a part holds its own
/// product's pixels and not its neighbour's. Counted are the pixels given to
/// the wrong product, either way, outside the few pixels the two share where
/// they are pressed together, as a share of one product's. The fillet's blunt
/// head or thin tail pressed on its neighbour's straight flank is the hard
/// case: the nearest point across lies on the flank, off the boundary.
TEST(ProductSplit, CutsAlongTheBoundaryBetweenTheTwoProducts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> turn(0.0, 2 * M_PI), press(1.0, 4.0);
  const cv::Size size(800, 640);
  for (FoodProduct product : pickcell::test::kFoodProducts) {
    const Polygon2 outline = product_outline(product, standard_dims(product));
    int cut = 0;
    double worst = 0.0;
    for (int k = 0; k < 12; ++k) {
      const double a_angle = turn(rng), b_angle = turn(rng), heading = turn(rng);
      const Vec2 a_at(400, 320), u(std::cos(heading), std::sin(heading));
      const Vec2 b_at = touching_at(outline, a_at, a_angle, outline, b_angle, u, press(rng), size);
      cv::Mat grey(size, CV_8UC1, cv::Scalar(215));
      const Polygon2 a = placed(outline, kSplitPxPerM, a_at, a_angle);
      const Polygon2 b = placed(outline, kSplitPxPerM, b_at, b_angle);
      fill(grey, a, 70);
      fill(grey, b, 70);
      test::add_noise(grey, 5.0, 3 + k);
      const VisionResult found =
          find_products(grey, settings_for(product), standard_grasp(product));
      if (found.products.size() != 2) continue;
      ++cut;
      const cv::Mat ma = mask_of(a, size), mb = mask_of(b, size);
      cv::Mat shared;
      cv::bitwise_and(ma, mb, shared);
      for (const FoundProduct& p : found.products) {
        Polygon2 part;
        for (const Vec2& q : p.contour_px) part.push_back(q);
        const cv::Mat mp = mask_of(part, size);
        // The part's own product is the one it holds more of.
        cv::Mat in_a, in_b;
        cv::bitwise_and(mp, ma, in_a);
        cv::bitwise_and(mp, mb, in_b);
        const bool is_a = cv::countNonZero(in_a) > cv::countNonZero(in_b);
        const cv::Mat& own = is_a ? ma : mb;
        const cv::Mat& other = is_a ? mb : ma;
        cv::Mat wrong = cv::Mat::zeros(size, CV_8UC1), lost, not_part, not_shared;
        cv::bitwise_not(shared, not_shared);
        cv::bitwise_and(mp, other, wrong, not_shared);  // the neighbour's, taken
        cv::bitwise_not(mp, not_part);
        cv::bitwise_and(own, not_part, lost, not_shared);  // its own, left out
        const double share = (cv::countNonZero(wrong) + cv::countNonZero(lost)) /
                             static_cast<double>(cv::countNonZero(own));
        worst = std::max(worst, share);
        EXPECT_LT(share, 0.01) << to_string(product) << " " << k;
      }
    }
    std::printf("%-15s %2d of 12 pairs cut, worst part %.2f%% of a product on the wrong side\n",
                std::string(to_string(product)).c_str(), cut, 100.0 * worst);
    EXPECT_GE(cut, 10) << to_string(product);
  }
}

TEST(ProductSplit, NeverCutsASingleProductOfAnyPlausibleSize) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> turn(0.0, 2 * M_PI);
  for (FoodProduct product : pickcell::test::kFoodProducts)
    for (double scale : {0.8, 1.0, 1.15, 1.25}) {
      FoodDims dims = standard_dims(product);
      dims.length_m *= scale;
      dims.width_m *= scale;
      dims.narrow_m *= scale;
      cv::Mat grey(640, 800, CV_8UC1, cv::Scalar(215));
      fill(grey, placed(product_outline(product, dims), kSplitPxPerM, {400, 320}, turn(rng)), 70);
      test::add_noise(grey, 5.0, 2);
      const VisionResult found =
          find_products(grey, settings_for(product), standard_grasp(product));
      ASSERT_EQ(found.products.size(), 1u) << to_string(product) << " " << scale;
      EXPECT_FALSE(found.products[0].split);
      EXPECT_TRUE(found.unsplit.empty());
    }
}

TEST(ProductSplit, RefusesAClumpOfThreeAndSaysWhy) {
  const Polygon2 burger =
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(215));
  // Three burgers side by side, each pressed 3 px into the next.
  for (double x : {150.0, 150.0 + 165.0, 150.0 + 330.0})
    fill(grey, placed(burger, kSplitPxPerM, {x, 240}, 0.0), 70);
  const VisionSettings settings = settings_for(FoodProduct::kBurger);
  const VisionResult found = find_products(grey, settings, standard_grasp(FoodProduct::kBurger));
  EXPECT_TRUE(found.products.empty());
  ASSERT_EQ(found.unsplit.size(), 1u);
  EXPECT_EQ(found.unsplit[0].reason, SplitRefusal::kMoreThanTwo);
  EXPECT_NEAR(found.unsplit[0].centroid_px.x(), 315.0, 2.0);
  EXPECT_EQ(to_string(found.unsplit[0].reason), "more_than_two");
}

TEST(ProductSplit, RefusesARegionWithNoNeck) {
  // Two burgers' worth of area in one convex region: nothing to cut at.
  const double area_px =
      2.0 *
      polygon_area(product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger))) *
      kSplitPxPerM * kSplitPxPerM;
  const double w = std::sqrt(area_px / 2.0);
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(215));
  cv::rectangle(grey, cv::Rect(100, 150, static_cast<int>(2 * w), static_cast<int>(w)), 70,
                cv::FILLED);
  VisionSettings settings = settings_for(FoodProduct::kBurger);
  VisionResult found = find_products(grey, settings, standard_grasp(FoodProduct::kBurger));
  EXPECT_TRUE(found.products.empty());
  ASSERT_EQ(found.unsplit.size(), 1u);
  EXPECT_EQ(found.unsplit[0].reason, SplitRefusal::kNoNeck);
  // Splitting turned off: a pair is reported, not cut.
  const Polygon2 burger =
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
  grey.setTo(215);
  fill(grey, placed(burger, kSplitPxPerM, {200, 240}, 0.0), 70);
  fill(grey, placed(burger, kSplitPxPerM, {365, 240}, 0.0), 70);
  settings.split_touching = false;
  found = find_products(grey, settings, standard_grasp(FoodProduct::kBurger));
  EXPECT_TRUE(found.products.empty());
  ASSERT_EQ(found.unsplit.size(), 1u);
  EXPECT_EQ(found.unsplit[0].reason, SplitRefusal::kSplitOff);
}

TEST(ProductSplit, RefusesLimitsOutOfOrder) {
  Blob blob;
  SplitLimits limits{1000.0, 500.0, 400.0, 2600.0};
  EXPECT_THROW(split_touching_pair(blob, limits, {10, 10}), InvalidInput);
  limits = {0.0, 500.0, 1600.0, 2600.0};
  EXPECT_THROW(split_touching_pair(blob, limits, {10, 10}), InvalidInput);
  // A region of no outline is refused, not a crash.
  limits = {1000.0, 500.0, 1600.0, 2600.0};
  blob.area_px = 2000.0;
  EXPECT_EQ(split_touching_pair(blob, limits, {10, 10}).refusal, SplitRefusal::kNoNeck);
}

}  // namespace
}  // namespace pickcell::food
