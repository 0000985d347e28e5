// The vision's errors on rendered products against the batch's error budget.
//
// The batch (food_batch) does not render images: it takes each product's true
// inertia vector from its outline and adds FoodPlacementErrors' centroid and
// axis errors. This test renders products as the camera sees them, runs the
// vision, and measures what its errors really are: both lightings, the four
// products with their natural variation, at the cell's resolution (the
// paper's 500 × 582 px sensor, at CameraView's 1.5 px/mm: a 33 × 39 cm
// field). The budget must cover the measured spread (its sd at least the
// measured root mean square, bias included), and not by more than a factor
// kSlack, or the batch would model a camera much worse than the one it has.
// The renderer has no lens blur, distortion or calibration error, which a
// real camera adds to what is measured here: hence a slack of 5, not 1.
//
// Printed with:
//   build/release/tests/food_drivers_tests --gtest_filter='FoodVisionAccuracy*'
// What it printed (seeded, 240 products per lighting): centroid rms 0.068 mm
// and axis rms 0.072 deg under both lightings, every product included (the
// trapezoid alone 0.114 mm and 0.120 deg, its corners; the burger 0.034 mm).
// Under fluorescent light one fillet on the frame's lit side used to lose
// its thin tail to the upper bound (2.5 mm off): the lamps' gradient spread
// the belt's grey over the product's; the bounds are now found on the frame
// flattened by the belt's light (belt_light.hpp), and the threshold keeps
// each product's whole footprint under both lightings, so their errors are
// the same: the pixel lattice's, a lower bound for a real camera. With
// products cut by the border in the frame, the whole ones: 0.077 mm, 0.075 deg.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "../../food_test_constants.hpp"
#include "food_vision_truth.hpp"
#include "pickcell/drivers/sim/food/food_batch.hpp"
#include "pickcell/drivers/sim/food/food_scene.hpp"

namespace pickcell::sim::food {
namespace {

using namespace pickcell::food;

using pickcell::test::kDeg;
/// How far the budget may lie above what is measured.
constexpr double kSlack = 5.0;

/// Running sums of one error component.
struct Spread {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  void add(double x) { sum += x, sum2 += x * x, ++n; }
  double mean() const { return n ? sum / n : 0.0; }
  double rms() const { return n ? std::sqrt(sum2 / n) : 0.0; }
  double sd() const { return n ? std::sqrt(std::max(0.0, sum2 / n - mean() * mean())) : 0.0; }
};

struct Measured {
  Spread centroid_m;  ///< x and y errors pooled (the budget is per axis)
  Spread axis_rad;
  int flipped = 0, missed = 0;
};

/// The paper's camera at the cell's scale.
CameraView cell_view() {
  CameraView view;
  view.cols = 500;
  view.rows = 582;
  return view;
}

/// `frames` frames of `per_frame` products lying apart (touching_share 0) or
/// with pairs touching, of one product under one lighting.
void measure(FoodProduct product, Lighting lighting, double touching_share, int frames,
             int per_frame, Measured& out, std::uint64_t seed) {
  const CameraView view = cell_view();
  FoodSceneSpec spec;
  spec.product = product;
  spec.products = per_frame;
  spec.touching_share = touching_share;
  spec.clearance_m = 0.005;
  std::mt19937_64 rng(seed);
  VisionSettings settings;
  settings.product = product;
  settings.px_per_m = view.px_per_m;
  const ProductGrasp grasp = standard_grasp(product);
  for (int f = 0; f < frames; ++f) {
    const FoodScene scene = make_food_scene(spec, view, rng);
    const cv::Mat grey = render_food_image(scene.items, lighting, view, seed * 1000 + f);
    const VisionResult found = find_products(grey, settings, grasp);
    for (std::size_t i = 0; i < scene.items.size(); ++i) {
      const bool touching =
          std::any_of(scene.touching.begin(), scene.touching.end(),
                      [&](const auto& p) { return p.first == int(i) || p.second == int(i); });
      if (touching_share > 0.0 && !touching) continue;  // the pairs only
      const auto e = test::error_of(scene.items[i], view, found.products, 15.0);
      if (!e) {
        ++out.missed;
        continue;
      }
      out.centroid_m.add(e->centroid_m.x());
      out.centroid_m.add(e->centroid_m.y());
      out.axis_rad.add(e->axis_rad);
      // The burger's ellipse has no direction to get right.
      if (e->flipped && product != FoodProduct::kBurger) ++out.flipped;
    }
  }
}

void print(const char* what, const Measured& m, const FoodPlacementErrors& budget) {
  std::printf(
      "%-34s n=%4d  centroid rms %.3f mm (mean %+.3f, sd %.3f) = %.2f of %.3f mm;  "
      "axis rms %.3f deg (mean %+.3f, sd %.3f) = %.2f of %.3f deg;  flipped %d, missed %d\n",
      what, m.axis_rad.n, m.centroid_m.rms() * 1e3, m.centroid_m.mean() * 1e3,
      m.centroid_m.sd() * 1e3, m.centroid_m.rms() / budget.centroid_sd_m,
      budget.centroid_sd_m * 1e3, m.axis_rad.rms() / kDeg, m.axis_rad.mean() / kDeg,
      m.axis_rad.sd() / kDeg, m.axis_rad.rms() / budget.axis_sd_rad, budget.axis_sd_rad / kDeg,
      m.flipped, m.missed);
}

TEST(FoodVisionAccuracy, TheBatchsErrorBudgetCoversTheVisionOnRenderedProducts) {
  const FoodPlacementErrors budget;  // the batch's defaults
  for (Lighting lighting : {Lighting::kLightTable, Lighting::kFluorescentBelt}) {
    Measured all;
    for (FoodProduct product : pickcell::test::kFoodProducts) {
      Measured one;
      measure(product, lighting, 0.0, 20, 3, one, 7 + static_cast<int>(product));
      print((std::string(to_string(lighting)) + " " + std::string(to_string(product))).c_str(), one,
            budget);
      all.centroid_m.sum += one.centroid_m.sum, all.centroid_m.sum2 += one.centroid_m.sum2;
      all.centroid_m.n += one.centroid_m.n;
      all.axis_rad.sum += one.axis_rad.sum, all.axis_rad.sum2 += one.axis_rad.sum2;
      all.axis_rad.n += one.axis_rad.n;
      all.flipped += one.flipped, all.missed += one.missed;
    }
    print((std::string(to_string(lighting)) + " all products").c_str(), all, budget);
    const std::string name(to_string(lighting));
    EXPECT_EQ(all.missed, 0) << name;
    EXPECT_EQ(all.flipped, 0) << name;
    EXPECT_LE(all.centroid_m.rms(), budget.centroid_sd_m) << name;
    EXPECT_LE(all.axis_rad.rms(), budget.axis_sd_rad) << name;
    EXPECT_GE(all.centroid_m.rms(), budget.centroid_sd_m / kSlack) << name;
    EXPECT_GE(all.axis_rad.rms(), budget.axis_sd_rad / kSlack) << name;
  }
}

/// Products cut from a touching pair are measured on their part of the
/// region: printed against the same budget, which does not claim to cover
/// them (the batch places no products touching).
TEST(FoodVisionAccuracy, SplitProductsAreMeasuredLessExactly) {
  const FoodPlacementErrors budget;
  for (Lighting lighting : {Lighting::kLightTable, Lighting::kFluorescentBelt}) {
    Measured all;
    for (FoodProduct product : pickcell::test::kFoodProducts) {
      Measured one;
      measure(product, lighting, 1.0, 5, 2, one, 70 + static_cast<int>(product));
      all.centroid_m.sum += one.centroid_m.sum, all.centroid_m.sum2 += one.centroid_m.sum2;
      all.centroid_m.n += one.centroid_m.n;
      all.axis_rad.sum += one.axis_rad.sum, all.axis_rad.sum2 += one.axis_rad.sum2;
      all.axis_rad.n += one.axis_rad.n;
      all.flipped += one.flipped, all.missed += one.missed;
    }
    print((std::string(to_string(lighting)) + " split pairs").c_str(), all, budget);
    EXPECT_EQ(all.missed, 0);
    EXPECT_LT(all.centroid_m.rms(), 0.002);
    EXPECT_LT(all.axis_rad.rms(), 2.0 * kDeg);
  }
}

/// How far the item's outline reaches from its own origin.
double reach_m(const FoodItem& item) {
  double r = 0.0;
  for (const Vec2& p : item.outline_m) r = std::max(r, p.norm());
  return r;
}

/// Whether two items' outlines lie at least `gap_m` apart (their vertices:
/// the outlines are dense).
bool apart(const FoodItem& a, const FoodItem& b, double gap_m) {
  if ((a.at_m - b.at_m).norm() > reach_m(a) + reach_m(b) + gap_m) return true;
  const Polygon2 pa = belt_outline(a), pb = belt_outline(b);
  if (outlines_overlap(pa, pb)) return false;
  for (const Vec2& p : pa)
    for (const Vec2& q : pb)
      if ((p - q).norm() < gap_m) return false;
  return true;
}

/// Whether any of the item's outline lies outside the frame.
bool cut_by_border(const FoodItem& item, const CameraView& view) {
  for (const Vec2& p : belt_outline(item)) {
    const Vec2 px = belt_to_image(view, p);
    if (px.x() < 0.5 || px.y() < 0.5 || px.x() > view.cols - 1.5 || px.y() > view.rows - 1.5)
      return true;
  }
  return false;
}

/// Products cut by the border put their grey on the border too: the
/// histogram's bounds must still take the belt for the belt (they used to
/// find no product mode and the frame went unmeasured). Seeded frames of
/// three products whole in the frame and two to four the border cuts (each
/// about a third to two thirds in), both lightings, the four products.
TEST(FoodVisionAccuracy, WithProductsCutByTheBorderTheWholeOnesAreMeasured) {
  const FoodPlacementErrors budget;
  const CameraView view = cell_view();
  int cut_found = 0;
  for (Lighting lighting : {Lighting::kLightTable, Lighting::kFluorescentBelt}) {
    Measured whole;
    for (FoodProduct product : pickcell::test::kFoodProducts) {
      FoodSceneSpec spec;
      spec.product = product;
      spec.products = 3;
      spec.clearance_m = 0.008;
      std::mt19937_64 rng(300 + static_cast<int>(product));
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      VisionSettings settings;
      settings.product = product;
      settings.px_per_m = view.px_per_m;
      const ProductGrasp grasp = standard_grasp(product);
      for (int f = 0; f < 4; ++f) {
        FoodScene scene = make_food_scene(spec, view, rng);
        const std::size_t n_whole = scene.items.size();
        // Cut ones: the centre a third of the reach inside an edge or out
        // of it, clear of the others by the clearance.
        for (int k = 0; k < 2 + f % 3; ++k) {
          FoodItem item = make_food_item(product, spec.spread, rng);
          for (int t = 0; t < 200; ++t) {
            item.angle_rad = 2.0 * M_PI * unit(rng);
            const double in_px = (unit(rng) - 0.5) * 0.6 * reach_m(item) * view.px_per_m;
            const double along = unit(rng);
            const int side = static_cast<int>(4.0 * unit(rng));
            const Vec2 px = side == 0   ? Vec2(in_px, along * view.rows)
                            : side == 1 ? Vec2(view.cols - 1 - in_px, along * view.rows)
                            : side == 2 ? Vec2(along * view.cols, in_px)
                                        : Vec2(along * view.cols, view.rows - 1 - in_px);
            item.at_m = image_to_belt(view, px);
            const bool clear = std::all_of(
                scene.items.begin(), scene.items.end(),
                [&](const FoodItem& other) { return apart(item, other, spec.clearance_m); });
            if (clear && cut_by_border(item, view)) {
              scene.items.push_back(item);
              break;
            }
          }
        }
        ASSERT_GT(scene.items.size(), n_whole) << "no cut product placed";
        const cv::Mat grey = render_food_image(scene.items, lighting, view, 900 + f);
        VisionResult found;
        ASSERT_NO_THROW(found = find_products(grey, settings, grasp))
            << to_string(lighting) << " " << to_string(product) << " frame " << f;
        for (std::size_t i = 0; i < n_whole; ++i) {
          const auto e = test::error_of(scene.items[i], view, found.products, 15.0);
          if (!e) {
            ++whole.missed;
            continue;
          }
          EXPECT_FALSE(e->found->touches_border);
          whole.centroid_m.add(e->centroid_m.x());
          whole.centroid_m.add(e->centroid_m.y());
          whole.axis_rad.add(e->axis_rad);
          if (e->flipped && product != FoodProduct::kBurger) ++whole.flipped;
        }
        // A product found about a cut item is flagged; each flagged one lies
        // about a cut item (none whole).
        for (const FoundProduct& p : found.products) {
          const auto near = [&](const FoodItem& item) {
            return (p.inertia_px.origin - belt_to_image(view, item.at_m)).norm() <
                   reach_m(item) * view.px_per_m;
          };
          const bool about_cut =
              std::any_of(scene.items.begin() + n_whole, scene.items.end(), near);
          const bool about_whole =
              std::any_of(scene.items.begin(), scene.items.begin() + n_whole, near);
          if (about_cut && !about_whole) {
            EXPECT_TRUE(p.touches_border) << "a cut product not flagged";
            cut_found += p.touches_border;
          }
          if (p.touches_border) {
            EXPECT_TRUE(about_cut) << "a flagged product about no cut one";
          }
        }
      }
    }
    print((std::string(to_string(lighting)) + " whole, with cut ones").c_str(), whole, budget);
    EXPECT_EQ(whole.missed, 0);
    EXPECT_EQ(whole.flipped, 0);
    EXPECT_LE(whole.centroid_m.rms(), budget.centroid_sd_m);
    EXPECT_LE(whole.axis_rad.rms(), budget.axis_sd_rad);
  }
  std::printf("products cut by the border found and flagged: %d\n", cut_found);
  EXPECT_GT(cut_found, 16);  // most frames' cut products hold half a product or more
}

}  // namespace
}  // namespace pickcell::sim::food
