// The GenICam camera adapter against Aravis's own fake GigE Vision camera on
// loopback (GVCP control and GVSP streaming over 127.0.0.1), drawing a known
// image, and the pixel conversions alone.

#include "pickcell/drivers/genicam/genicam_color_camera.hpp"

#include <arv.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "../../../drivers/src/genicam/pixel_conversion.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/steady_cell_clock.hpp"

namespace pickcell::drivers {
namespace {

/// A red square (RGB8 255,0,0) on a dark grey field, whatever the frame size
/// (read from the fake's registers: the buffer does not carry it yet here).
void draw_red_square(ArvBuffer* buffer, void* fake_camera, guint32, guint32,
                     ArvPixelFormat format) {
  auto* fake = static_cast<ArvFakeCamera*>(fake_camera);
  guint32 w = 0, h = 0;
  arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, &w);
  arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, &h);
  // The fake sets the buffer's received size after this callback; its data
  // is allocated for the whole payload, width × height × bytes per pixel.
  auto* data = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  const std::size_t bpp = format == ARV_PIXEL_FORMAT_RGB_8_PACKED ? 3 : 1;
  const std::size_t size = static_cast<std::size_t>(w) * h * bpp;
  for (guint32 y = 0; y < h; ++y) {
    for (guint32 x = 0; x < w; ++x) {
      const std::size_t at = (static_cast<std::size_t>(y) * w + x) * bpp;
      if (at + bpp > size) return;
      const bool inside = x >= w / 4 && x < w / 2 && y >= h / 4 && y < h / 2;
      std::uint8_t* p = data + at;
      if (bpp == 3) {
        p[0] = inside ? 255 : 40;
        p[1] = inside ? 0 : 40;
        p[2] = inside ? 0 : 40;
      } else {
        p[0] = inside ? 200 : 40;
      }
    }
  }
}

/// Aravis's GigE Vision fake camera, serving on 127.0.0.1 in this process.
class FakeGigECamera : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_ = arv_gv_fake_camera_new("127.0.0.1", "GV01");
    ASSERT_TRUE(arv_gv_fake_camera_is_running(fake_));
    ArvFakeCamera* camera = arv_gv_fake_camera_get_fake_camera(fake_);
    arv_fake_camera_set_fill_pattern(camera, draw_red_square, camera);
  }
  void TearDown() override {
    g_clear_object(&fake_);
    arv_shutdown();
  }

  GenicamCameraConfig config(std::string format = "RGB8") const {
    GenicamCameraConfig c;
    c.device = "127.0.0.1";
    c.pixel_format = std::move(format);
    c.frame_rate_hz = 20.0;
    c.exposure_us = 1000.0;
    c.calibration.pixel_to_base_m = cv::Matx23d(0.001, 0, 0.2, 0, 0.001, -0.1);
    return c;
  }

  ArvGvFakeCamera* fake_ = nullptr;
  SteadyCellClock clock_;
};

TEST_F(FakeGigECamera, CapturesTheCamerasImageAsBgrWithTheConfiguredCalibration) {
  GenicamColorCamera camera(config(), clock_);
  camera.configure();
  EXPECT_NE(camera.description().find("Aravis Fake"), std::string::npos) << camera.description();
  camera.activate();
  const ColorFrame frame = camera.capture();
  ASSERT_EQ(frame.status, PortStatus::kOk);
  ASSERT_EQ(frame.bgr.type(), CV_8UC3);
  const int w = frame.bgr.cols, h = frame.bgr.rows;
  ASSERT_GT(w, 16);
  // The red square reads red in BGR order: blue 0, green 0, red 255.
  const cv::Vec3b inside = frame.bgr.at<cv::Vec3b>(3 * h / 8, 3 * w / 8);
  EXPECT_EQ(inside, cv::Vec3b(0, 0, 255));
  EXPECT_EQ(frame.bgr.at<cv::Vec3b>(7 * h / 8, 7 * w / 8), cv::Vec3b(40, 40, 40));
  EXPECT_LE(frame.t_s, clock_.now_s());
  EXPECT_GE(camera.counters().frames, 1u);
  const PlaneCalibration cal = camera.calibration();
  EXPECT_DOUBLE_EQ(cal.pixel_to_base_m(0, 2), 0.2);
  // A later capture is a newer frame.
  const ColorFrame next = camera.capture();
  ASSERT_EQ(next.status, PortStatus::kOk);
  EXPECT_GE(next.t_s, frame.t_s);
  camera.deactivate();
  EXPECT_EQ(camera.capture().status, PortStatus::kNotActive);
}

TEST_F(FakeGigECamera, Mono8ComesOutGreyInThreeChannels) {
  GenicamColorCamera camera(config("Mono8"), clock_);
  camera.configure();
  camera.activate();
  const ColorFrame frame = camera.capture();
  ASSERT_EQ(frame.status, PortStatus::kOk);
  const int w = frame.bgr.cols, h = frame.bgr.rows;
  EXPECT_EQ(frame.bgr.at<cv::Vec3b>(3 * h / 8, 3 * w / 8), cv::Vec3b(200, 200, 200));
}

TEST_F(FakeGigECamera, SettingsTheCameraDoesNotOfferAreRefusedByPointer) {
  GenicamCameraConfig odd = config("BGR8");  // we convert it; the fake does not offer it
  GenicamColorCamera a(odd, clock_);
  try {
    a.configure();
    FAIL() << "BGR8 was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/pixel_format");
    EXPECT_NE(std::string(e.what()).find("RGB8"), std::string::npos) << e.what();  // what it offers
  }
  // 5 us is a valid setting (validate()), but below the fake camera's 10 us.
  GenicamCameraConfig quick = config();
  quick.exposure_us = 5.0;
  GenicamColorCamera b(quick, clock_);
  try {
    b.configure();
    FAIL() << "an exposure of 5 us was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/exposure_us");
    EXPECT_NE(std::string(e.what()).find("range"), std::string::npos) << e.what();
  }
  // One no camera has is refused before any camera is opened.
  GenicamCameraConfig bright = config();
  bright.exposure_us = 1e12;
  try {
    GenicamColorCamera never(bright, clock_);
    FAIL() << "an exposure of 1e12 us was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/exposure_us");
  }
  GenicamCameraConfig absent = config();
  absent.device = "Nobody-Camera-0";
  GenicamColorCamera c(absent, clock_);
  EXPECT_THROW(c.configure(), IoError);
  EXPECT_EQ(c.state(), LifecycleState::kError);
}

TEST(GenicamPixels, ConvertsEveryFormatAndRefusesShortData) {
  using genicam::to_bgr;
  const std::uint8_t rgb[] = {255, 0, 0, 0, 255, 0};
  const auto a = to_bgr("RGB8", rgb, sizeof rgb, 2, 1);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(a->at<cv::Vec3b>(0, 1), cv::Vec3b(0, 255, 0));
  EXPECT_FALSE(to_bgr("RGB8", rgb, sizeof rgb - 1, 2, 1));
  EXPECT_FALSE(to_bgr("YUV422", rgb, sizeof rgb, 2, 1));
  EXPECT_FALSE(to_bgr("Mono8", rgb, sizeof rgb, 0, 1));
  // A uniform red field in GenICam's BayerRG: R at (even, even).
  std::vector<std::uint8_t> bayer(8 * 8, 0);
  for (int y = 0; y < 8; y += 2)
    for (int x = 0; x < 8; x += 2) bayer[y * 8 + x] = 200;
  const auto r = to_bgr("BayerRG8", bayer.data(), bayer.size(), 8, 8);
  ASSERT_TRUE(r);
  const cv::Vec3b mid = r->at<cv::Vec3b>(4, 4);
  EXPECT_GT(mid[2], 150);  // red
  EXPECT_LT(mid[0], 30);   // no blue
  EXPECT_LT(mid[1], 30);   // no green
}

}  // namespace
}  // namespace pickcell::drivers
