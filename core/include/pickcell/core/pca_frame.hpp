#pragma once
// Principal component frame of a segmented cloud (meat paper, sections IV-A/B).

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/point_cloud.hpp"

namespace pickcell {

/// The PCA frame of a cloud and the spread along its axes.
struct PcaFrame {
  /// Origin at the centroid; x along the largest principal axis, z along the
  /// smallest, pointing towards `up` (the camera); y = z × x.
  Pose X_cloud_pca = Pose::Identity();
  /// Variances along x, y, z of the frame (m²), descending.
  Vec3 variances_m2 = Vec3::Zero();
  /// Bounding box of the points in the PCA frame.
  Eigen::AlignedBox3d box_pca;
};

/// Centroid and covariance of a cloud, in one (vectorised) pass.
struct CloudMoments {
  Vec3 centroid = Vec3::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< m², divided by n
};

/// Throws InvalidInput for an empty cloud.
CloudMoments compute_moments(const Points& points);

/// Computes the PCA frame in two passes over the points: the moments, then the
/// third moment and box along the axes they give.
///
/// Sign convention, so that the frame is a function of the point *set* and follows
/// the cloud when it moves (equivariance):
///  - z points to the side of `up` (the camera's direction in the cloud frame);
///  - x points to the side where the cloud's third central moment along x is
///    positive (its longer tail). For a nearly symmetric cloud, whose skew is below
///    1e-3 of its spread, x falls back to the side of the cloud frame's +x (then +y).
PcaFrame compute_pca_frame(const Points& points, const Vec3& up = Vec3::UnitZ());

}  // namespace pickcell

namespace pickcell {

/// The points expressed in the PCA frame (x-y is the PCA plane, z the height above it).
Points to_pca_frame(const Points& points_cloud, const PcaFrame& frame);

}  // namespace pickcell
