#include "pickcell/core/cycle/packml_state.hpp"

#include <gtest/gtest.h>

namespace pickcell {
namespace {

using C = PackmlCommand;
using S = PackmlState;

TEST(PackmlState, ACycleGoesFromIdleThroughExecuteToComplete) {
  EXPECT_EQ(packml_transition(S::kIdle, C::kStart), S::kStarting);
  EXPECT_EQ(packml_settled(S::kStarting), S::kExecute);
  EXPECT_EQ(packml_transition(S::kExecute, C::kHold), S::kHolding);
  EXPECT_EQ(packml_settled(S::kHolding), S::kHeld);
  EXPECT_EQ(packml_transition(S::kHeld, C::kResume), S::kExecute);
  EXPECT_EQ(packml_settled(S::kCompleting), S::kComplete);
  EXPECT_EQ(packml_transition(S::kComplete, C::kStart), S::kStarting);
  EXPECT_EQ(packml_transition(S::kComplete, C::kReset), S::kResetting);
  EXPECT_EQ(packml_settled(S::kResetting), S::kIdle);
}

TEST(PackmlState, StopAndAbortNeedAResetBeforeTheNextStart) {
  EXPECT_EQ(packml_transition(S::kExecute, C::kStop), S::kStopping);
  EXPECT_EQ(packml_settled(S::kStopping), S::kStopped);
  EXPECT_FALSE(packml_transition(S::kStopped, C::kStart));
  EXPECT_EQ(packml_transition(S::kStopped, C::kReset), S::kResetting);
  EXPECT_EQ(packml_transition(S::kHeld, C::kAbort), S::kAborting);
  EXPECT_FALSE(packml_transition(S::kAborted, C::kStart));
  EXPECT_FALSE(packml_transition(S::kAborted, C::kAbort));
  EXPECT_FALSE(packml_transition(S::kAborted, C::kStop));
  EXPECT_EQ(packml_transition(S::kAborted, C::kReset), S::kResetting);
}

TEST(PackmlState, CommandsOutOfPlaceAreRefused) {
  EXPECT_FALSE(packml_transition(S::kIdle, C::kHold));
  EXPECT_FALSE(packml_transition(S::kIdle, C::kResume));
  EXPECT_FALSE(packml_transition(S::kExecute, C::kStart));
  EXPECT_FALSE(packml_transition(S::kExecute, C::kReset));
  EXPECT_FALSE(packml_transition(S::kStopping, C::kStop));
  EXPECT_TRUE(packml_cycle_active(S::kHeld));
  EXPECT_FALSE(packml_cycle_active(S::kComplete));
  EXPECT_EQ(to_string(S::kHeld), "Held");
}

}  // namespace
}  // namespace pickcell
