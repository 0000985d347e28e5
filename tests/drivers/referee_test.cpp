#include "pickcell/drivers/sim/meat/referee.hpp"

#include <gtest/gtest.h>

namespace pickcell::sim {
namespace {

using Outcome = TrialOutcome;

TEST(Referee, TheFirstFailureStands) {
  Referee referee;
  referee.open_pick();
  EXPECT_FALSE(referee.decided());
  referee.record(Outcome::kFL, 2, 1.5, "cup 2 never sealed");
  referee.record(Outcome::kFM, 0, 3.0, "cup 0 lost vacuum during the motion");
  referee.record(Outcome::kS, -1, 4.0, "placed on the belt");
  EXPECT_EQ(referee.verdict().outcome, Outcome::kFL);
  EXPECT_EQ(referee.verdict().cup, 2);
  EXPECT_EQ(referee.verdict().t_s, 1.5);
  EXPECT_EQ(referee.verdict().reason, "cup 2 never sealed");
}

TEST(Referee, ADoubleLiftOutranksACupFailureButNotAnother) {
  Referee referee;
  referee.open_pick();
  referee.record(Outcome::kFL, 1, 1.0, "cup 1 lost vacuum during the lift");
  referee.record(Outcome::kFML, -1, 1.1, "the piece below came along");
  referee.record(Outcome::kFML, -1, 1.2, "the box came along");
  EXPECT_EQ(referee.verdict().outcome, Outcome::kFML);
  EXPECT_EQ(referee.verdict().reason, "the piece below came along");
}

TEST(Referee, NothingCountsOutsideAnOpenPick) {
  Referee referee;
  referee.record(Outcome::kFL, 0, 0.5, "before any capture");
  EXPECT_FALSE(referee.decided());
  referee.open_pick();
  referee.record(Outcome::kS, -1, 2.0, "placed on the belt");
  referee.close_pick();
  referee.record(Outcome::kFML, -1, 2.5, "after the pick");
  EXPECT_EQ(referee.verdict().outcome, Outcome::kS);
  referee.open_pick();  // the next pick starts undecided
  EXPECT_FALSE(referee.decided());
}

}  // namespace
}  // namespace pickcell::sim
