// The transition after the strike (grasp_transition.hpp): the outcome follows
// from the imbalance, the mass and the friction, nothing else.

#include "pickcell/drivers/sim/food/grasp_transition.hpp"

#include <gtest/gtest.h>

#include "pickcell/core/food/food_cell_params.hpp"
#include "pickcell/core/food/product_finder.hpp"
#include "pickcell/drivers/sim/food/food_item.hpp"

namespace pickcell::sim::food {
namespace {

using namespace pickcell::food;

struct Scene {
  Polygon2 outline;
  PlanarVector grasp;
  pickcell::food::FoodCellParams params;
  TransitionBody body;
};

/// A burger of the given short-axis deviation, grasped with the fixed vector.
Scene burger(double width_deviation) {
  Scene s;
  FoodDims d = standard_dims(FoodProduct::kBurger);
  d.width_m *= 1.0 + width_deviation;
  const FoodItem item = make_exact_item(FoodProduct::kBurger, d);
  s.outline = belt_outline(item);
  s.grasp = online_grasp(inertia_vector(s.outline), standard_grasp(FoodProduct::kBurger), 1.0);
  s.params = standard_food_params(FoodProduct::kBurger);
  s.body.mass_kg = item.mass_kg;
  return s;
}

TransitionResult run(const Scene& s) {
  return simulate_transition(s.outline, s.grasp, s.params.gripper, s.params.mechanics, s.body);
}

TEST(GraspTransition, TheStandardBurgerBarelyMovesAndIsHeld) {
  // The fixed vector's fingers reach the standard burger at one radius; the
  // side tips' compliant contacts push a little off their axes, so it settles
  // about a tenth of a millimetre over, against a 7% narrow burger's three.
  const TransitionResult r = run(burger(0.0));
  EXPECT_EQ(r.end, TransitionEnd::kHeld) << r.reason;
  EXPECT_TRUE(r.presence());
  EXPECT_LT(r.peak_shift_m.norm(), 0.3e-3);
  EXPECT_LT(r.peak_shift_m.norm(), 0.5 * run(burger(-0.07)).peak_shift_m.norm());
  EXPECT_GT(r.lift_capacity_n, r.lift_load_n);
}

TEST(GraspTransition, AnImbalanceShiftsTheProductBeyondWhatTheBeltHolds) {
  Scene s = burger(0.07);
  const TransitionResult r = run(s);
  EXPECT_GT(r.grasp.force_n.norm(), 1.5);
  EXPECT_GT(r.peak_shift_m.norm(), 1e-5);
  // Along the imbalance.
  EXPECT_GT(r.peak_shift_m.normalized().dot(r.grasp.force_n.normalized()), 0.9);
  // A belt that holds it all: it does not move before the lift.
  s.body.belt_friction = 10.0;
  EXPECT_LT(run(s).peak_shift_m.norm(), 1e-9);
}

TEST(GraspTransition, WhereTheSurfaceIsSlipperyTheSideFingersSlideOff) {
  // 7% narrow: the fixed vector puts the side fingers where the outline
  // turns away, about 33° off their axes. Their compliant contacts take
  // (k_t/k_n) tan 33° ≈ 0.3 of their normal load across, and the product's
  // shift under the stuck tips adds to it: a surface as slippery as μ 0.35
  // there lets go, the rubber's 0.8 holds.
  Scene s = burger(-0.07);
  s.body.contact_friction = {0.8, 0.35, 0.35};
  const TransitionResult r = run(s);
  EXPECT_EQ(r.end, TransitionEnd::kSlippedOut) << r.reason;
  EXPECT_FALSE(r.presence());
  EXPECT_GT(std::max(r.peak_friction_use[1], r.peak_friction_use[2]), 1.0);
  s.body.contact_friction = {0.8, 0.8, 0.8};
  EXPECT_EQ(run(s).end, TransitionEnd::kHeld);
}

TEST(GraspTransition, AProductTooHeavyForTheFingersFrictionDropsOnTheLift) {
  Scene s = burger(0.0);
  s.body.mass_kg = 2.0;
  const TransitionResult r = run(s);
  EXPECT_EQ(r.end, TransitionEnd::kDroppedOnLift);
  EXPECT_LT(r.lift_capacity_n, r.lift_load_n);
}

TEST(GraspTransition, AGraspOffTheProductHoldsNothing) {
  Scene s = burger(0.0);
  s.grasp.origin += Vec2(0.03, 0.0);
  const TransitionResult r = run(s);
  EXPECT_EQ(r.end, TransitionEnd::kNoGrasp);
  EXPECT_FALSE(r.reason.empty());
}

}  // namespace
}  // namespace pickcell::sim::food
