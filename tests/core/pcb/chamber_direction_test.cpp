#include "pickcell/core/pcb/chamber_direction.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pickcell::pcb {
namespace {

TEST(ChamberDirection, VacuumIsAtmosphereMinusChamberPressure) {
  const ChamberVacuum p = chamber_vacuum(101325.0, {101325.0, 100325.0, 99325.0, 101300.0});
  EXPECT_DOUBLE_EQ(p[0], 0.0);
  EXPECT_DOUBLE_EQ(p[1], 1000.0);
  EXPECT_DOUBLE_EQ(p[2], 2000.0);
  EXPECT_DOUBLE_EQ(p[3], 25.0);
  EXPECT_DOUBLE_EQ(mean_vacuum_pa(p), 3025.0 / 4.0);
}

// Eq. 1 with Fig. 3b's layout: chambers 1 and 4 on +x, 3 and 4 on +y.
TEST(ChamberDirection, PointsTowardTheChamberWithMoreVacuum) {
  const double t = 10.0;
  const struct {
    ChamberVacuum p;
    Vec2 expected;
  } cases[] = {
      {{500, 0, 0, 0}, Vec2(1, -1).normalized()},   // chamber 1: +x -y
      {{0, 500, 0, 0}, Vec2(-1, -1).normalized()},  // chamber 2: -x -y
      {{0, 0, 500, 0}, Vec2(-1, 1).normalized()},   // chamber 3: -x +y
      {{0, 0, 0, 500}, Vec2(1, 1).normalized()},    // chamber 4: +x +y
      {{500, 0, 0, 500}, Vec2(1, 0)},               // 1 and 4: +x
      {{0, 0, 500, 500}, Vec2(0, 1)},               // 3 and 4: +y
  };
  for (const auto& c : cases) {
    const Vec2 v = haptic_direction_tool(c.p, t);
    EXPECT_NEAR(v.x(), c.expected.x(), 1e-12);
    EXPECT_NEAR(v.y(), c.expected.y(), 1e-12);
  }
}

TEST(ChamberDirection, IsNormalisedWhateverTheMagnitude) {
  for (double scale : {0.02, 1.0, 300.0}) {
    const Vec2 v = haptic_direction_tool({100 * scale, 40 * scale, 70 * scale, 300 * scale}, 1.0);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12) << scale;
  }
}

TEST(ChamberDirection, IsZeroWhenEveryChamberIsInTheNoise) {
  EXPECT_TRUE(haptic_direction_tool({9.9, 2.0, 0.0, 5.0}, 10.0).isZero());
  // One chamber above the floor is enough to trust the reading.
  EXPECT_FALSE(haptic_direction_tool({10.5, 2.0, 0.0, 5.0}, 10.0).isZero());
  // The belt's floor is higher.
  EXPECT_TRUE(haptic_direction_tool({17.0, 2.0, 0.0, 5.0}, 18.0).isZero());
}

TEST(ChamberDirection, IsZeroWhenTheChambersBalance) {
  EXPECT_TRUE(haptic_direction_tool({800, 800, 800, 800}, 10.0).isZero());
}

}  // namespace
}  // namespace pickcell::pcb
