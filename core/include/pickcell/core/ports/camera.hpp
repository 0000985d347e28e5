#pragma once
// Port: the 3D camera above the box.

#include <opencv2/core/mat.hpp>

#include "pickcell/core/point_cloud.hpp"
#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell {

/// One capture: the segmented cloud of the top-most piece, and images to show.
struct CameraFrame {
  PortStatus status = PortStatus::kOk;
  double t_s = 0.0;
  Points cloud_base;  ///< segmented top piece, robot base frame, metres
  cv::Mat depth_m;    ///< CV_32F, metres from the camera; NaN where no return
  cv::Mat rgb;        ///< CV_8UC3 for the console
};

/// Captures the box and segments its top-most piece.
class Camera : public Component {
 public:
  using Component::Component;
  virtual CameraFrame capture() = 0;
};

}  // namespace pickcell
