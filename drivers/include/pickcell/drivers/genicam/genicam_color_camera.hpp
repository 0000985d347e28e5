#pragma once
// A GenICam 2D camera through Aravis (GigE Vision or USB3 Vision), as the
// colour camera over a PCB table or belt: opened by its Aravis device id (or
// its address), set to a pixel format, an exposure and a frame rate that are
// checked against what the camera offers, streaming into a few buffers of its
// own. capture() hands out the newest complete frame as BGR; a frame the
// camera sent incomplete is never one. The camera-to-robot calibration is the
// config's (hand-eye, done at commissioning).

#include <memory>
#include <string>

#include "pickcell/core/ports/cell_clock.hpp"
#include "pickcell/core/ports/color_camera.hpp"

namespace pickcell::drivers {

/// The settings of a `genicam` camera.
struct GenicamCameraConfig {
  std::string device;  ///< an Aravis device id ("Aravis-Fake-GV01") or an IP address
  /// RGB8, BGR8, Mono8 or one of the 8-bit Bayer patterns (BayerRG8 ...).
  std::string pixel_format = "RGB8";
  double exposure_us = 10000.0;
  double frame_rate_hz = 5.0;      ///< the PCB paper's belt camera runs at 5 Hz
  double capture_timeout_s = 1.0;  ///< capture() waits this long for a frame
  int buffers = 4;
  PlaneCalibration calibration;
};

/// Throws InvalidInput naming the field (JSON pointer below the device) of the
/// first bad setting.
void validate(const GenicamCameraConfig& config);

/// Counters for the console and `drivers check`.
struct GenicamCounters {
  std::uint64_t frames = 0;      ///< complete frames received
  std::uint64_t incomplete = 0;  ///< frames the camera sent broken (missing packets ...)
};

class GenicamColorCamera : public ColorCamera {
 public:
  GenicamColorCamera(GenicamCameraConfig config, const CellClock& clock);
  ~GenicamColorCamera() override;

  ColorFrame capture() override;
  PlaneCalibration calibration() const override { return config_.calibration; }
  double frame_rate_hz() const override { return config_.frame_rate_hz; }

  /// What configure() found: vendor, model, serial, sensor size.
  std::string description() const;
  GenicamCounters counters() const { return counters_; }

 protected:
  void on_configure() override;
  void on_activate() override;
  void on_deactivate() override;

 private:
  class Device;
  GenicamCameraConfig config_;
  const CellClock& clock_;
  std::unique_ptr<Device> device_;
  GenicamCounters counters_;
};

}  // namespace pickcell::drivers
