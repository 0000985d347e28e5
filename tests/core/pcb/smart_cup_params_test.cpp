#include "pickcell/core/pcb/smart_cup_params.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {
namespace {

TEST(SmartCupParams, DefaultsAreThePapersAndValid) {
  const SmartCupParams p;
  EXPECT_DOUBLE_EQ(p.noise_threshold_pa, 10.0);
  EXPECT_DOUBLE_EQ(p.pause_s, 0.05);
  EXPECT_DOUBLE_EQ(p.lift_m, 0.015);
  EXPECT_DOUBLE_EQ(p.step_m, 0.005);
  EXPECT_DOUBLE_EQ(p.hold_vacuum_pa, 2000.0);
  EXPECT_DOUBLE_EQ(p.time_limit_s, 10.0);
  EXPECT_EQ(p.encoder_pulses_per_rev, 2000);
  EXPECT_DOUBLE_EQ(p.workspace_length_m, 0.53);
  EXPECT_NO_THROW(validate(p));
}

TEST(SmartCupParams, NamesTheFieldOutOfRange) {
  const struct {
    void (*spoil)(SmartCupParams&);
    const char* pointer;
  } cases[] = {
      {[](SmartCupParams& p) { p.step_m = 0.0; }, "/step_m"},
      {[](SmartCupParams& p) { p.lift_m = 0.5; }, "/lift_m"},
      {[](SmartCupParams& p) { p.hold_vacuum_pa = -1.0; }, "/hold_vacuum_pa"},
      {[](SmartCupParams& p) { p.noise_threshold_pa = std::numeric_limits<double>::quiet_NaN(); },
       "/noise_threshold_pa"},
      {[](SmartCupParams& p) { p.time_limit_s = std::numeric_limits<double>::infinity(); },
       "/time_limit_s"},
      {[](SmartCupParams& p) { p.encoder_pulses_per_rev = 0; }, "/encoder_pulses_per_rev"},
      {[](SmartCupParams& p) { p.workspace_length_m = 0.0; }, "/workspace_length_m"},
      {[](SmartCupParams& p) { p.hover_step_scale = 0.5; }, "/hover_step_scale"},
  };
  for (const auto& c : cases) {
    SmartCupParams p;
    c.spoil(p);
    try {
      validate(p);
      ADD_FAILURE() << c.pointer << " accepted";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.field(), c.pointer);
    }
  }
}

}  // namespace
}  // namespace pickcell::pcb
