#pragma once
// Test helper: a UR arm's settings that point at a fake controller. Apart from
// the fake itself on purpose: the fake speaks the wire protocol and knows
// nothing of the client's types.

#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/drivers/ur/ur_robot_arm.hpp"

namespace pickcell::fakes {

/// RTDE, dashboard and script ports of `fake` on 127.0.0.1, streaming at `frequency_hz`.
inline drivers::ur::UrArmConfig arm_config_for(const FakeUrController& fake,
                                               double frequency_hz = 250.0) {
  drivers::ur::UrArmConfig c;
  c.rtde.port = fake.rtde_port();
  c.rtde.frequency_hz = frequency_hz;
  c.dashboard.port = fake.dashboard_port();
  c.script.port = fake.script_port();
  return c;
}

}  // namespace pickcell::fakes
