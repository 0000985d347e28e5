#pragma once
// Port: a 2D colour camera looking down on a plane (a table or a belt), with
// its calibration to the robot base.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell {

/// Pixel to robot base plane: base (x, y) in metres = affine * (u, v, 1).
/// A top-down camera over a flat table or belt is affine to well below a
/// millimetre; a tilted camera would need a homography here.
struct PlaneCalibration {
  cv::Matx23d pixel_to_base_m = cv::Matx23d(1, 0, 0, 0, 1, 0);
  double plane_z_m = 0.0;  ///< the plane's height in the base frame
};

/// One capture.
struct ColorFrame {
  PortStatus status = PortStatus::kOk;
  double t_s = 0.0;
  cv::Mat bgr;  ///< CV_8UC3
};

class ColorCamera : public Component {
 public:
  using Component::Component;

  virtual ColorFrame capture() = 0;
  /// The camera-to-robot calibration (hand-eye, done before the cell runs).
  virtual PlaneCalibration calibration() const = 0;
  /// The frame rate the camera runs at (Hz); the PCB paper's belt camera runs at 5.
  virtual double frame_rate_hz() const = 0;
};

}  // namespace pickcell
