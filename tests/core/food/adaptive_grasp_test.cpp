// The adaptive grasp (adaptive_grasp.hpp): on a product off its size it finds,
// near the fixed vector's grasp, one that the gripper can make with a much
// smaller imbalance; on a standard one it stays where the fixed vector is.

#include "pickcell/core/food/adaptive_grasp.hpp"

#include <gtest/gtest.h>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_cell_params.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::food {
namespace {

struct Case {
  Polygon2 outline;
  PlanarVector fixed;
  FoodCellParams params;
};

/// A product of `product` with its width off by `width_deviation`, turned and
/// moved on the belt, and the fixed vector's grasp on it.
Case product_case(FoodProduct product, double width_deviation) {
  Case c;
  FoodDims d = standard_dims(product);
  d.width_m *= 1.0 + width_deviation;
  const Eigen::Rotation2Dd turn(0.7);
  for (const Vec2& p : product_outline(product, d, 360))
    c.outline.push_back(Vec2(0.6, 0.05) + turn * p);
  c.fixed = online_grasp(inertia_vector(c.outline), standard_grasp(product), 1.0);
  c.params = standard_food_params(product);
  return c;
}

AdaptiveGrasp search(const Case& c, const AdaptiveSearch& s = {}) {
  return adaptive_grasp(c.outline, c.fixed, c.params.gripper, c.params.mechanics, s);
}

TEST(AdaptiveGrasp, OnABurgerTenPercentOffItTakesOutMostOfTheImbalance) {
  for (const double deviation : {-0.10, 0.10}) {
    const Case c = product_case(FoodProduct::kBurger, deviation);
    const AdaptiveGrasp a = search(c);
    std::printf(
        "burger %+.0f%%: fixed %.2f N, adaptive %.3f N at (%.2f, %.2f) mm %.2f deg, %d grasps\n",
        100 * deviation, a.fixed_imbalance_n, a.imbalance_n, 1e3 * a.offset_m.x(),
        1e3 * a.offset_m.y(), a.turn_rad * 180 / M_PI, a.evaluations);
    EXPECT_GT(a.fixed_imbalance_n, 2.0) << deviation;
    EXPECT_LT(a.imbalance_n, 0.1 * a.fixed_imbalance_n) << deviation;
    EXPECT_TRUE(a.deformation.feasible) << a.deformation.infeasible;
    // The grasp it reports is the one it simulated.
    const GraspDeformation again =
        simulate_grasp(c.outline, a.grasp, c.params.gripper, c.params.mechanics);
    EXPECT_NEAR(again.force_n.norm(), a.deformation.force_n.norm(), 1e-12);
    EXPECT_NEAR((a.grasp.origin - c.fixed.origin - a.offset_m).norm(), 0.0, 1e-12);
    // Within its few millimetres and degrees.
    EXPECT_LE(a.offset_m.cwiseAbs().maxCoeff(), 0.004 + 1e-12);
    EXPECT_LE(std::abs(a.turn_rad), 4.0 * M_PI / 180.0 + 1e-12);
    // The burger's imbalance is along its short axis: the centre moves along
    // it, by about the outline's change there.
    EXPECT_GT(a.offset_m.norm(), 0.5e-3);
  }
}

TEST(AdaptiveGrasp, OnAStandardProductItStaysAtTheFixedVectorsGrasp) {
  for (const FoodProduct p : {FoodProduct::kBurger, FoodProduct::kTrapezoid}) {
    const Case c = product_case(p, 0.0);
    const AdaptiveGrasp a = search(c);
    EXPECT_LT(a.fixed_imbalance_n, 0.05) << to_string(p);
    EXPECT_LE(a.imbalance_n, a.fixed_imbalance_n) << to_string(p);
    EXPECT_LT(a.offset_m.norm(), 0.1e-3) << to_string(p);
  }
}

TEST(AdaptiveGrasp, ItIsNeverWorseThanTheFixedGraspAndStaysInItsRange) {
  const Case c = product_case(FoodProduct::kTrapezoid, 0.06);
  const AdaptiveGrasp a = search(c);
  EXPECT_LE(a.imbalance_n, a.fixed_imbalance_n);
  // No room to search: the fixed grasp itself.
  const AdaptiveGrasp none = search(c, {0.0, 0.0});
  EXPECT_EQ(none.offset_m, Vec2::Zero());
  EXPECT_EQ(none.turn_rad, 0.0);
  EXPECT_DOUBLE_EQ(none.imbalance_n, none.fixed_imbalance_n);
  // A narrower range finds no better grasp than the wider one.
  const AdaptiveGrasp narrow = search(c, {0.001, 1.0 * M_PI / 180.0});
  EXPECT_LE(narrow.offset_m.cwiseAbs().maxCoeff(), 0.001 + 1e-12);
  EXPECT_GE(narrow.imbalance_n, a.imbalance_n - 1e-9);
  // The same outline, the same answer.
  const AdaptiveGrasp twice = search(c);
  EXPECT_EQ(twice.grasp.origin, a.grasp.origin);
  EXPECT_EQ(twice.grasp.angle_rad, a.grasp.angle_rad);
}

TEST(AdaptiveGrasp, TheMomentCountsAsTheForceThatTurnsTheProductAsMuchAtItsRadius) {
  GraspDeformation g;
  g.force_n = Vec2(3.0, 0.0);
  g.moment_nm = 0.04 * 4.0;
  EXPECT_DOUBLE_EQ(weighed_imbalance_n(g, 0.04), 5.0);
}

TEST(AdaptiveGrasp, ABadRangeIsRefused) {
  const Case c = product_case(FoodProduct::kBurger, 0.0);
  EXPECT_THROW(search(c, {-0.001, 0.01}), InvalidInput);
  EXPECT_THROW(search(c, {0.001, 1.0}), InvalidInput);
}

}  // namespace
}  // namespace pickcell::food
