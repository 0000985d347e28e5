#pragma once
// Camera to robot for the food cell: the homogeneous transform of the belt
// plane (a homography) from image pixels to the belt's frame in metres,
// estimated from at least four correspondences, with each one's residual; and
// the pick position predicted from the belt's travel since the capture.

#include <Eigen/Core>
#include <vector>

#include "pickcell/core/geometry.hpp"

namespace pickcell::food {

/// One correspondence: where a mark is in the image, and on the belt plane.
struct BeltPointPair {
  Vec2 image_px = Vec2::Zero();
  Vec2 belt_m = Vec2::Zero();
};

struct BeltCalibration {
  Eigen::Matrix3d H_belt_image = Eigen::Matrix3d::Identity();  ///< px → m, H(2,2) = 1
  std::vector<double> residuals_m;  ///< |H(p_i) − q_i| per correspondence
  double rms_m = 0.0;
  double max_m = 0.0;
};

/// The least-squares homography (OpenCV's, refined on the reprojection error).
/// Throws InvalidInput for fewer than 4 pairs, non-finite values, or marks
/// that do not span the plane (three or more on one line).
BeltCalibration calibrate_belt(const std::vector<BeltPointPair>& pairs);

/// A pixel on the belt plane.
Vec2 image_to_belt(const Eigen::Matrix3d& H_belt_image, const Vec2& image_px);

/// Where a product seen at `at_capture_m` is once the belt has run `travel_m`
/// along `belt_direction` (a unit vector in the belt frame).
Vec2 predict_on_belt(const Vec2& at_capture_m, const Vec2& belt_direction, double travel_m);

}  // namespace pickcell::food
