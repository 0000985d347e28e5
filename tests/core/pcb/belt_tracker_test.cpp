#include "pickcell/core/pcb/belt_tracker.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {
namespace {

TEST(BeltTracker, ConvertsPulsesToTravel) {
  const BeltTracker belt(2000, 0.05);
  EXPECT_NEAR(belt.metres_per_pulse(), std::numbers::pi * 0.05 / 2000, 1e-15);
  EXPECT_NEAR(belt.travel_m(2000), std::numbers::pi * 0.05, 1e-12);  // one revolution
  EXPECT_NEAR(belt.travel_m(-100), -100 * belt.metres_per_pulse(), 1e-15);
}

// Eqs. 4-5: a point set at count d_k is carried by d_{k+1} - d_k along the belt (+y).
TEST(BeltTracker, CarriesAPointAlongTheBeltAxis) {
  const BeltTracker belt(SmartCupParams{});
  const Vec2 p(0.4, -0.1);
  const Vec2 q = belt.carried(p, 1000, 1000 + 4000);
  EXPECT_DOUBLE_EQ(q.x(), p.x());
  EXPECT_NEAR(q.y() - p.y(), 4000 * belt.metres_per_pulse(), 1e-12);
  EXPECT_EQ(belt.carried(p, 7, 7), p);
}

TEST(BeltTracker, RefusesAMeaninglessEncoder) {
  EXPECT_THROW(BeltTracker(0, 0.05), InvalidInput);
  EXPECT_THROW(BeltTracker(2000, 0.0), InvalidInput);
}

}  // namespace
}  // namespace pickcell::pcb
