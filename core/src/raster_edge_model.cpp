#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pickcell/core/edge_model.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell {
namespace {

/// The points of one raster cell that lie furthest along -x, +x, -y and +y.
struct CellExtremes {
  Eigen::Vector2f min_x, max_x, min_y, max_y;
  int count = 0;

  void add(const Eigen::Vector2f& p) {
    if (count++ == 0) {
      min_x = max_x = min_y = max_y = p;
      return;
    }
    if (p.x() < min_x.x()) min_x = p;
    if (p.x() > max_x.x()) max_x = p;
    if (p.y() < min_y.y()) min_y = p;
    if (p.y() > max_y.y()) max_y = p;
  }
  Vec2 furthest(const Vec2& direction) const {
    const Eigen::Vector2f* best = &min_x;
    double best_dot = direction.dot(min_x.cast<double>());
    for (const Eigen::Vector2f* p : {&max_x, &min_y, &max_y}) {
      const double d = direction.dot(p->cast<double>());
      if (d > best_dot) {
        best_dot = d;
        best = p;
      }
    }
    return best->cast<double>();
  }
};

}  // namespace

Polygon2 RasterEdgeModel::outline(const Points& points_pca, double alpha_m) const {
  if (points_pca.size() < 3) throw InvalidInput("an edge model needs at least 3 points");
  Eigen::AlignedBox2d box;
  for (const auto& p : points_pca) box.extend(Vec2(p.x(), p.y()));

  // Pad by alpha and a few cells so that the dilation never reaches the border.
  const double alpha_cells = alpha_m / cell_m_;
  const int pad = static_cast<int>(std::ceil(alpha_cells)) + 3;
  const Vec2 origin = box.min() - Vec2::Constant(pad * cell_m_);
  const int cols = static_cast<int>(std::ceil(box.sizes().x() / cell_m_)) + 2 * pad + 1;
  const int rows = static_cast<int>(std::ceil(box.sizes().y() / cell_m_)) + 2 * pad + 1;

  // 0 where a point falls, 255 elsewhere: the distance transform then gives every
  // cell its distance to the nearest point. Each cell also keeps its extreme
  // points along x and y, so the traced outline can run through real points.
  cv::Mat empty(rows, cols, CV_8UC1, cv::Scalar(255));
  std::vector<CellExtremes> extremes(static_cast<std::size_t>(rows * cols));
  for (const auto& p : points_pca) {
    const int c = static_cast<int>((p.x() - origin.x()) / cell_m_);
    const int r = static_cast<int>((p.y() - origin.y()) / cell_m_);
    empty.at<unsigned char>(r, c) = 0;
    extremes[static_cast<std::size_t>(r * cols + c)].add(Eigen::Vector2f(p.x(), p.y()));
  }

  // Closing by a disc of radius alpha = dilation then erosion, each one exact
  // Euclidean distance transform and a threshold.
  cv::Mat distance_to_point;
  cv::distanceTransform(empty, distance_to_point, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Mat dilated = distance_to_point <= alpha_cells;
  cv::Mat distance_to_outside;
  cv::distanceTransform(dilated, distance_to_outside, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Mat closed = distance_to_outside > alpha_cells;

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(closed, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) throw InvalidInput("the cloud has no closed outline at this alpha");
  std::size_t largest = 0;
  double largest_area = -1.0;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const double area = cv::contourArea(contours[i]);
    if (area > largest_area) {
      largest_area = area;
      largest = i;
    }
  }
  const std::vector<cv::Point>& contour = contours[largest];

  // Cell centres of the traced boundary, in metres, counter-clockwise.
  Polygon2 centers;
  centers.reserve(contour.size());
  for (const cv::Point& q : contour) {
    centers.emplace_back(origin.x() + (q.x + 0.5) * cell_m_, origin.y() + (q.y + 0.5) * cell_m_);
  }
  std::vector<cv::Point> cells(contour.begin(), contour.end());
  if (signed_area(centers) < 0.0) {
    std::reverse(centers.begin(), centers.end());
    std::reverse(cells.begin(), cells.end());
  }

  // Move each boundary cell to its point furthest out along the outline's normal
  // (cells that a bridge closed have no points and keep their centre). This takes
  // out the pixel staircase and the half-cell bias of the centres.
  Polygon2 polygon;
  polygon.reserve(centers.size());
  const std::size_t n = centers.size();
  constexpr std::size_t kTangentReach = 2;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 tangent = centers[(i + kTangentReach) % n] - centers[(i + n - kTangentReach) % n];
    const Vec2 outward(tangent.y(), -tangent.x());
    const CellExtremes& cell = extremes[static_cast<std::size_t>(cells[i].y * cols + cells[i].x)];
    const Vec2 p = cell.count > 0 ? cell.furthest(outward) : centers[i];
    if (polygon.empty() || (p - polygon.back()).squaredNorm() > 1e-12) polygon.push_back(p);
  }
  while (polygon.size() > 1 && (polygon.front() - polygon.back()).squaredNorm() <= 1e-12) {
    polygon.pop_back();
  }
  // Neighbouring cells pick points at slightly different depths. A Douglas-Peucker
  // pass at a quarter cell takes out most of that zig-zag; a whole cell would cut
  // corners inside the concave hull (see the header).
  std::vector<cv::Point2f> snapped;
  snapped.reserve(polygon.size());
  for (const Vec2& p : polygon) {
    snapped.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  std::vector<cv::Point2f> simplified;
  cv::approxPolyDP(snapped, simplified, 0.25 * cell_m_, true);
  polygon.clear();
  for (const cv::Point2f& p : simplified) polygon.emplace_back(p.x, p.y);
  if (polygon.size() < 3)
    throw InvalidInput("the cloud's outline collapsed to fewer than 3 vertices");
  return polygon;
}

std::unique_ptr<EdgeModel> make_edge_model(std::string_view name) {
  if (name == "fast") return std::make_unique<RasterEdgeModel>();
  if (name == "pcl") return std::make_unique<PclConcaveHullEdgeModel>();
  throw InvalidInput("edge model \"" + std::string(name) + "\" is not one of fast, pcl");
}

}  // namespace pickcell
