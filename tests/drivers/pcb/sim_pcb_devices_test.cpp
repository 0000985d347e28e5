#include "pickcell/drivers/sim/pcb/sim_pcb_devices.hpp"

#include <gtest/gtest.h>

#include "flat_board.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/pcb/grasp_point.hpp"

namespace pickcell::sim::pcb {
namespace {

void bring_up(Component& c) {
  c.configure();
  c.activate();
}

TEST(SimPcbDevices, ReadNothingUntilActive) {
  PcbWorld world(PcbSceneConfig{}, flat_board(), BoardPose{}, 1);
  SimChamberSensor chambers(world);
  SimConveyor conveyor(world);
  SimColorCamera camera(world);
  EXPECT_EQ(chambers.read().status, PortStatus::kNotActive);
  EXPECT_TRUE(chambers.read().vacuum_pa.empty());
  EXPECT_EQ(conveyor.read().status, PortStatus::kNotActive);
  EXPECT_EQ(camera.capture().status, PortStatus::kNotActive);
  EXPECT_THROW(chambers.activate(), StateError);  // not configured
  bring_up(chambers);
  EXPECT_EQ(chambers.read().status, PortStatus::kOk);
  chambers.deactivate();
  EXPECT_EQ(chambers.read().status, PortStatus::kNotActive);
}

TEST(SimPcbDevices, ChambersReadTheSealWhileTheCupIsDownAndTheAirAfter) {
  BoardPose pose;
  pose.xy_m = Vec2(0.5, 0.0);
  PcbSceneConfig scene;
  scene.sensor_noise_pa = 0.0;
  PcbWorld world(scene, flat_board(), pose, 1);
  SimChamberSensor chambers(world);
  bring_up(chambers);
  EXPECT_EQ(chambers.chamber_count(), 4u);
  for (float p : chambers.read().vacuum_pa) EXPECT_LT(p, 20.0f);
  world.press(Vec2(0.5, 0.039), 0.0, 0.0011, 0.05, Vec2::Zero());  // half over the edge
  const ChamberReading down = chambers.read();
  ASSERT_EQ(down.vacuum_pa.size(), 4u);
  EXPECT_NEAR(down.t_s, 0.05, 1e-12);
  EXPECT_GT(down.vacuum_pa[0], 10.0f * down.vacuum_pa[3]);  // the board side holds more
  world.lift(0.3);                                          // no hold: the board stays
  for (float p : chambers.read().vacuum_pa) EXPECT_LT(p, 20.0f);
}

TEST(SimPcbDevices, TheConveyorCountsAndTheCameraSeesTheBoard) {
  PcbSceneConfig scene;
  scene.belt_velocity = Vec2(0.0, 0.094);
  scene.camera_error_m = 0.0;
  BoardPose pose;
  pose.xy_m = scene.camera_centre_m;
  PcbWorld world(scene, flat_board(), pose, 1);
  SimConveyor conveyor(world);
  SimColorCamera camera(world);
  bring_up(conveyor);
  bring_up(camera);
  const ColorFrame frame = camera.capture();
  ASSERT_EQ(frame.status, PortStatus::kOk);
  const auto uv = pickcell::pcb::contour_mean_px(
      pickcell::pcb::segment_board(frame.bgr, cv::Scalar(70, 70, 70), 60));
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR((pickcell::pcb::pixel_to_base(camera.calibration(), *uv) - pose.xy_m).norm(), 0.0,
              0.0015);
  const std::int64_t before = conveyor.read().encoder_count;
  world.advance(0.5);
  const ConveyorReading r = conveyor.read();
  EXPECT_GT(r.encoder_count, before);
  EXPECT_DOUBLE_EQ(r.speed_m_per_s, 0.094);
  EXPECT_DOUBLE_EQ(camera.frame_rate_hz(), 5.0);
}

}  // namespace
}  // namespace pickcell::sim::pcb
