#include "pickcell/core/food/belt_calibration.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

/// Whether the points leave a line: the smaller spread of their scatter
/// against the larger (1 for a square, 0 on a line).
double planarity(const std::vector<Vec2>& points) {
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Vec2& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::Matrix2d>(scatter).singularValues();
  return s[0] > 0.0 ? std::sqrt(s[1] / s[0]) : 0.0;
}

/// Whether any three of the points lie nearly on one line (relative to their spread).
bool three_on_a_line(const std::vector<Vec2>& p, double spread) {
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      for (std::size_t k = j + 1; k < p.size(); ++k) {
        const Vec2 a = p[j] - p[i], b = p[k] - p[i];
        if (std::abs(a.x() * b.y() - a.y() * b.x()) < 1e-6 * spread * spread) return true;
      }
  return false;
}

}  // namespace

BeltCalibration calibrate_belt(const std::vector<BeltPointPair>& pairs) {
  if (pairs.size() < 4)
    throw InvalidInput("a belt calibration needs at least 4 point pairs, not " +
                       std::to_string(pairs.size()));
  std::vector<Vec2> image, belt;
  std::vector<cv::Point2d> src, dst;
  for (const BeltPointPair& p : pairs) {
    if (!p.image_px.allFinite() || !p.belt_m.allFinite())
      throw InvalidInput("every coordinate must be a finite number");
    image.push_back(p.image_px);
    belt.push_back(p.belt_m);
    src.emplace_back(p.image_px.x(), p.image_px.y());
    dst.emplace_back(p.belt_m.x(), p.belt_m.y());
  }
  // A homography needs the marks to span the plane, in both frames.
  for (const auto* points : {&image, &belt}) {
    double spread = 0.0;
    for (const Vec2& p : *points) spread = std::max(spread, (p - points->front()).norm());
    if (planarity(*points) < 1e-3 || (pairs.size() == 4 && three_on_a_line(*points, spread)))
      throw InvalidInput("the marks lie on a line: place them across the belt plane");
  }
  cv::Mat H;
  try {
    H = cv::findHomography(src, dst, 0);
  } catch (const cv::Exception&) {
    H.release();
  }
  if (H.empty()) throw InvalidInput("no homography fits the marks: check the pairs");
  BeltCalibration c;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) c.H_belt_image(r, col) = H.at<double>(r, col);
  double sum = 0.0;
  for (const BeltPointPair& p : pairs) {
    const double e = (image_to_belt(c.H_belt_image, p.image_px) - p.belt_m).norm();
    c.residuals_m.push_back(e);
    sum += e * e;
    c.max_m = std::max(c.max_m, e);
  }
  c.rms_m = std::sqrt(sum / static_cast<double>(pairs.size()));
  return c;
}

Vec2 image_to_belt(const Eigen::Matrix3d& H, const Vec2& px) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(px.x(), px.y(), 1.0);
  return q.head<2>() / q.z();
}

Vec2 predict_on_belt(const Vec2& at_capture_m, const Vec2& belt_direction, double travel_m) {
  return at_capture_m + travel_m * belt_direction;
}

}  // namespace pickcell::food
