#include "pickcell/core/food/grasp_deformation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/deformation_curve.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::food {
namespace {

/// R² of the least-squares line through the points.
double r_squared(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  }
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  return cov * cov / (vx * vy);
}

TEST(GraspDeformation, TheTrapezoidsMomentAgainstB1IsLinearAndNilAtTheStandard) {
  // Fig. 15: b1 ±10% of its 3 cm, h and b fixed.
  const auto curve =
      deformation_curve(FoodProduct::kTrapezoid, FoodDimension::kNarrow, -0.10, 0.10, 21);
  ASSERT_EQ(curve.size(), 21u);
  std::vector<double> x, m;
  for (const DeformationPoint& p : curve) {
    EXPECT_TRUE(p.grasp.feasible) << p.deviation << ": " << p.grasp.infeasible;
    x.push_back(p.deviation);
    m.push_back(p.grasp.moment_nm);
  }
  EXPECT_EQ(curve[10].deviation, 0.0);
  EXPECT_NEAR(curve[10].grasp.moment_nm, 0.0, 1e-9);
  EXPECT_NEAR(curve[10].grasp.force_n.norm(), 0.0, 1e-6);
  EXPECT_GT(std::abs(curve.front().grasp.moment_nm), 1e-3);  // N·m: a few N·mm
  EXPECT_LT(curve.front().grasp.moment_nm * curve.back().grasp.moment_nm, 0.0);
  EXPECT_GE(r_squared(x, m), 0.95);
}

TEST(GraspDeformation, TheBurgersYForceRisesOnBothSidesOfTheStandardShortAxis) {
  // Fig. 16: the short axis ±15% of its 7.5 cm, the long axis fixed.
  const auto curve =
      deformation_curve(FoodProduct::kBurger, FoodDimension::kWidth, -0.15, 0.15, 31);
  const std::size_t mid = 15;
  EXPECT_NEAR(curve[mid].force_product_n.y(), 0.0, 1e-6);
  for (std::size_t i = mid + 1; i < curve.size(); ++i) {
    EXPECT_GT(std::abs(curve[i].force_product_n.y()), std::abs(curve[i - 1].force_product_n.y()));
    EXPECT_GT(std::abs(curve[mid - (i - mid)].force_product_n.y()),
              std::abs(curve[mid - (i - mid) + 1].force_product_n.y()));
  }
  // The burger is symmetric about its short axis: no force along it, no turn.
  for (const DeformationPoint& p : curve) {
    EXPECT_NEAR(p.force_product_n.x(), 0.0, 1e-6);
    EXPECT_NEAR(p.grasp.moment_nm, 0.0, 1e-9);
  }
  // "An imbalanced force of 2.3 N in the y direction" at a 7% size change.
  const auto at7 = deformation_curve(FoodProduct::kBurger, FoodDimension::kWidth, 0.0, 0.07, 2);
  EXPECT_NEAR(std::abs(at7[1].force_product_n.y()), 2.3, 0.35);
}

TEST(GraspDeformation, TheFingersCloseUntilTheyBalanceTheDrive) {
  const FoodProduct product = FoodProduct::kTrapezoid;
  const Polygon2 outline = product_outline(product, standard_dims(product), 720);
  const ProductGrasp grasp = standard_grasp(product);
  ThreeFingerGripper gripper = standard_gripper(grasp);
  const ProductMechanics mechanics = standard_mechanics(product);
  const GraspDeformation d = simulate_grasp(
      outline, online_grasp(inertia_vector(outline), grasp, 1.0), gripper, mechanics);
  double sum = 0.0;
  for (const FingerContact& f : d.fingers) {
    EXPECT_TRUE(f.touches);
    sum += f.steady_force_n;
    EXPECT_NEAR(f.initial_force_n,
                gripper.finger_speed_m_per_s *
                    std::sqrt(mechanics.contact_stiffness_n_per_m * gripper.finger_mass_kg),
                1e-12);
    EXPECT_NEAR(f.d_r_m, f.reach_m - gripper.ring_radius_m, 1e-15);
  }
  EXPECT_NEAR(sum, gripper.drive_force_n, 1e-9);
  // The strike or the squeeze, whichever is larger, against the vulnerability.
  double largest = 0.0;
  for (const FingerContact& f : d.fingers)
    largest = std::max({largest, f.initial_force_n, f.steady_force_n});
  EXPECT_NEAR(d.risk_index, largest / mechanics.vulnerability_n, 1e-12);
}

TEST(GraspDeformation, SaysWhyAGraspIsInfeasible) {
  const FoodProduct product = FoodProduct::kBurger;
  const ProductGrasp grasp = standard_grasp(product);
  const ProductMechanics mechanics = standard_mechanics(product);
  FoodDims big = standard_dims(product);
  big.width_m *= 1.15;
  const Polygon2 outline = product_outline(product, big, 720);
  const PlanarVector at = online_grasp(inertia_vector(outline), grasp, 1.0);

  ThreeFingerGripper tight = standard_gripper(grasp);
  tight.ring_outer_tol_m = 0.001;
  const GraspDeformation off_ring = simulate_grasp(outline, at, tight, mechanics);
  EXPECT_FALSE(off_ring.feasible);
  EXPECT_NE(off_ring.infeasible.find("outside the grasp ring"), std::string::npos);

  ThreeFingerGripper slippery = standard_gripper(grasp);
  slippery.friction = 0.2;
  const GraspDeformation slides = simulate_grasp(outline, at, slippery, mechanics);
  EXPECT_FALSE(slides.feasible);
  EXPECT_NE(slides.infeasible.find("friction cone"), std::string::npos);
  // A sliding finger bends and pushes off its axis.
  bool bent = false;
  for (const FingerContact& f : slides.fingers) bent = bent || std::abs(f.dtheta_f_rad) > 0.0;
  EXPECT_TRUE(bent);
}

/// The largest contact inclination |dθ_c| of the balanced (equal-reach)
/// grasp at `finger_angle_rad` on the standard outline, or infinity when no
/// such grasp exists.
double largest_inclination(FoodProduct product, double finger_angle_rad) {
  const Polygon2 outline = product_outline(product, standard_dims(product), 720);
  try {
    const ProductGrasp grasp = offline_grasp(outline, finger_angle_rad);
    const GraspDeformation d =
        simulate_grasp(outline, online_grasp(inertia_vector(outline), grasp, 1.0),
                       standard_gripper(grasp), standard_mechanics(product));
    double largest = 0.0;
    for (const FingerContact& f : d.fingers) largest = std::max(largest, std::abs(f.dtheta_c_rad));
    return largest;
  } catch (const InvalidInput&) {
    return std::numeric_limits<double>::infinity();
  }
}

TEST(GraspDeformation, TheFilletsStandardGraspIsBalancedAndDeepInItsCones) {
  // The off-line choice (food_product.hpp): the standard fillet's grasp at
  // the model's finger angle is balanced, every contact well inside μ 0.8's
  // 38.7° cone (the old lemon-shaped fillet's sat at 37.8°, on its edge), and
  // no other angle's balanced grasp puts its worst contact deeper.
  const FoodProduct fillet = FoodProduct::kFillet;
  const Polygon2 outline = product_outline(fillet, standard_dims(fillet), 720);
  const ProductGrasp grasp = standard_grasp(fillet);
  const ThreeFingerGripper gripper = standard_gripper(grasp);
  const GraspDeformation d =
      simulate_grasp(outline, online_grasp(inertia_vector(outline), grasp, 1.0), gripper,
                     standard_mechanics(fillet));
  ASSERT_TRUE(d.feasible) << d.infeasible;
  EXPECT_NEAR(d.force_n.norm(), 0.0, 1e-6);
  EXPECT_NEAR(d.moment_nm, 0.0, 1e-6);
  const double cone = std::atan(gripper.friction);
  const double chosen = largest_inclination(fillet, grasp_finger_angle_rad(fillet));
  std::printf("fillet: worst contact %.1f deg of a %.1f deg cone\n", chosen * 180.0 / M_PI,
              cone * 180.0 / M_PI);
  EXPECT_LT(chosen, cone - 12.0 * M_PI / 180.0);
  for (const FingerContact& f : d.fingers) {
    EXPECT_TRUE(f.in_cone && f.in_ring);
    EXPECT_NEAR(f.steady_force_n, gripper.drive_force_n / 3.0, 1e-6);
  }
  // The fingers repeat every 120°: every other first-finger angle, by degrees.
  for (int degrees = 0; degrees < 120; ++degrees)
    EXPECT_GE(largest_inclination(fillet, degrees * M_PI / 180.0), chosen - 1e-3) << degrees;
}

TEST(GraspDeformation, RefusesSettingsAndRangesOutOfBounds) {
  ThreeFingerGripper g;
  g.friction = 0.0;
  try {
    validate(g);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/gripper/friction");
  }
  ProductMechanics m;
  m.vulnerability_n = -1;
  EXPECT_THROW(validate(m), InvalidInput);
  EXPECT_THROW(deformation_curve(FoodProduct::kBurger, FoodDimension::kWidth, 0.1, -0.1, 5),
               InvalidInput);
  EXPECT_THROW(deformation_curve(FoodProduct::kBurger, FoodDimension::kNarrow, -0.1, 0.1, 5),
               InvalidInput);
  EXPECT_THROW(deformation_curve(FoodProduct::kBurger, FoodDimension::kWidth, -0.1, 0.1, 1),
               InvalidInput);
  EXPECT_THROW(food_dimension_from_name(FoodProduct::kBurger, "b1"), InvalidInput);
  EXPECT_EQ(food_dimension_from_name(FoodProduct::kTrapezoid, "b1"), FoodDimension::kNarrow);
}

}  // namespace
}  // namespace pickcell::food
