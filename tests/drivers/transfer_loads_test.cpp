#include "pickcell/drivers/sim/meat/transfer_loads.hpp"

#include <gtest/gtest.h>

namespace pickcell::sim {
namespace {

TEST(TransferLoads, AtRestEachCupCarriesItsShareOfTheWeight) {
  const SimHardware hw;
  const TransferLoads loads = transfer_loads({4.0, 0.5}, Vec3::Zero(), 3, hw);
  EXPECT_NEAR(loads.vertical_n, 4.0 * kGravity_m_per_s2, 1e-9);
  EXPECT_NEAR(loads.per_cup_n, 4.0 * kGravity_m_per_s2 / 3.0, 1e-9);
  EXPECT_EQ(loads.swing_n, 0.0);
}

TEST(TransferLoads, PeelLoadGrowsWithAcceleration) {
  const SimHardware hw;
  double previous = transfer_loads({4.0, 0.5}, Vec3::Zero(), 3, hw).per_cup_n;
  for (double a : {1.0, 2.0, 3.0, 6.0}) {
    const double load = transfer_loads({4.0, 0.5}, Vec3(a, 0.0, 0.0), 3, hw).per_cup_n;
    EXPECT_GT(load, previous + 1.0) << a;
    previous = load;
  }
  // Upward acceleration adds to the weight, downward takes from it.
  EXPECT_GT(transfer_loads({4.0, 0.5}, Vec3(0, 0, 2.0), 3, hw).vertical_n,
            transfer_loads({4.0, 0.5}, Vec3(0, 0, -2.0), 3, hw).vertical_n + 15.0);
}

TEST(TransferLoads, AFlopperOrHeavierLoadSwingsHarderAndFewerCupsShareIt) {
  const SimHardware hw;
  const Vec3 a(3.0, 0.0, 0.0);
  EXPECT_GT(transfer_loads({4.0, 0.6}, a, 3, hw).swing_n,
            transfer_loads({4.0, 0.2}, a, 3, hw).swing_n * 2.0);
  EXPECT_GT(transfer_loads({29.0, 0.5}, a, 3, hw).per_cup_n,
            transfer_loads({4.0, 0.5}, a, 3, hw).per_cup_n * 5.0);
  EXPECT_NEAR(transfer_loads({4.0, 0.5}, a, 2, hw).per_cup_n,
              1.5 * transfer_loads({4.0, 0.5}, a, 3, hw).per_cup_n, 1e-9);
}

}  // namespace
}  // namespace pickcell::sim
