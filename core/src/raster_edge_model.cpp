#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "pickcell/core/edge_model.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell {
namespace {

/// The raster's placement: cell (c, r) covers origin + [c, c+1) × [r, r+1) cells.
struct Grid {
  Vec2 origin;
  double cell_m;
  int cols;
  int rows;

  /// Every point lies above and right of the origin, so truncation is floor.
  int index_of(const Eigen::Vector3f& p) const {
    const int c = static_cast<int>((p.x() - origin.x()) / cell_m);
    const int r = static_cast<int>((p.y() - origin.y()) / cell_m);
    return r * cols + c;
  }
  Vec2 center(const cv::Point& q) const {
    return origin + Vec2((q.x + 0.5) * cell_m, (q.y + 0.5) * cell_m);
  }
};

/// The largest outer contour of a binary image.
std::vector<cv::Point> largest_contour(const cv::Mat& binary) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) throw InvalidInput("the cloud has no closed outline at this alpha");
  return *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
}

/// Drops the boundary points that pcl::ConcaveHull's triangles would bridge.
/// `ring` runs counter-clockwise through the outermost point of each traced cell,
/// so it zig-zags in and out between neighbouring cells' points. The hull keeps a
/// Delaunay triangle when its circumradius is at most alpha; a dent b between
/// its neighbours a and c therefore disappears under the hull when triangle abc
/// is that small. A stack walk (like a convex-hull scan, with this test in place
/// of "is it a left turn") takes those dents out, and the outline then runs in
/// chords between the outermost points, as the hull's does.
std::vector<cv::Point2f> bridge_small_dents(const std::vector<cv::Point2f>& ring, double alpha_m) {
  const auto bridged = [alpha_m](const cv::Point2f& a, const cv::Point2f& b, const cv::Point2f& c) {
    const double acx = c.x - a.x, acy = c.y - a.y;
    const double abx = b.x - a.x, aby = b.y - a.y;
    const double cross = acx * aby - acy * abx;  // > 0: b lies inside, left of a -> c
    if (cross <= 0.0) return false;
    const double ab = std::hypot(abx, aby);
    const double bc = std::hypot(c.x - b.x, c.y - b.y);
    const double ac = std::hypot(acx, acy);
    return ab * bc * ac <= 2.0 * alpha_m * cross;  // circumradius abc/(2|cross|) <= alpha
  };
  std::vector<cv::Point2f> current = ring;
  // Each pass is one walk round the ring; a second one settles the wrap-around.
  for (int pass = 0; pass < 4 && current.size() > 3; ++pass) {
    std::vector<cv::Point2f> kept;
    kept.reserve(current.size());
    for (const cv::Point2f& c : current) {
      while (kept.size() >= 2 && bridged(kept[kept.size() - 2], kept.back(), c)) kept.pop_back();
      kept.push_back(c);
    }
    while (kept.size() > 3 && bridged(kept[kept.size() - 2], kept.back(), kept.front())) {
      kept.pop_back();
    }
    if (kept.size() == current.size()) break;
    // Rotate so that the next pass starts where this one ended: the seam moves.
    std::rotate(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(kept.size() / 2),
                kept.end());
    current = std::move(kept);
  }
  return current;
}

}  // namespace

Polygon2 RasterEdgeModel::outline(const Points& points_pca, double alpha_m) const {
  if (points_pca.size() < 3) throw InvalidInput("an edge model needs at least 3 points");
  Eigen::AlignedBox2f box;
  for (const auto& p : points_pca) box.extend(p.head<2>());

  // Pad by alpha and a few cells so that the dilation never reaches the border.
  const double alpha_cells = alpha_m / cell_m_;
  const int pad = static_cast<int>(std::ceil(alpha_cells)) + 3;
  Grid grid;
  grid.cell_m = cell_m_;
  grid.origin = box.min().cast<double>() - Vec2::Constant(pad * cell_m_);
  grid.cols = static_cast<int>(std::ceil(box.sizes().x() / cell_m_)) + 2 * pad + 1;
  grid.rows = static_cast<int>(std::ceil(box.sizes().y() / cell_m_)) + 2 * pad + 1;

  // 0 where a point falls, 255 elsewhere: the distance transform then gives every
  // cell its distance to the nearest point.
  cv::Mat empty(grid.rows, grid.cols, CV_8UC1, cv::Scalar(255));
  unsigned char* cells = empty.ptr<unsigned char>();
  for (const auto& p : points_pca) cells[grid.index_of(p)] = 0;

  // Closing by a disc of radius alpha = dilation then erosion, each one exact
  // Euclidean distance transform and a threshold.
  cv::Mat distance_to_point;
  cv::distanceTransform(empty, distance_to_point, cv::DIST_L2, cv::DIST_MASK_5);
  const cv::Mat dilated = distance_to_point <= alpha_cells;
  cv::Mat distance_to_outside;
  cv::distanceTransform(dilated, distance_to_outside, cv::DIST_L2, cv::DIST_MASK_5);
  const cv::Mat closed = distance_to_outside > alpha_cells;

  // The traced boundary cells, counter-clockwise, with their outward normals.
  std::vector<cv::Point> contour = largest_contour(closed);
  Polygon2 centers;
  centers.reserve(contour.size());
  for (const cv::Point& q : contour) centers.push_back(grid.center(q));
  if (signed_area(centers) < 0.0) {
    std::reverse(centers.begin(), centers.end());
    std::reverse(contour.begin(), contour.end());
  }
  const std::size_t n = centers.size();
  constexpr std::size_t kTangentReach = 2;
  std::vector<Eigen::Vector2f> normals(n);
  std::vector<int> slot_of_cell(static_cast<std::size_t>(grid.rows * grid.cols), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 tangent = centers[(i + kTangentReach) % n] - centers[(i + n - kTangentReach) % n];
    normals[i] = Eigen::Vector2f(static_cast<float>(tangent.y()), static_cast<float>(-tangent.x()));
    slot_of_cell[static_cast<std::size_t>(contour[i].y * grid.cols + contour[i].x)] =
        static_cast<int>(i);
  }

  // Move each boundary cell to its point furthest out along the outline's normal
  // (cells that a bridge closed have no points and keep their centre). This takes
  // out the pixel staircase and the half-cell bias of the centres.
  std::vector<Eigen::Vector2f> best(n);
  std::vector<float> best_score(n, -std::numeric_limits<float>::infinity());
  for (const auto& p : points_pca) {
    const int slot = slot_of_cell[static_cast<std::size_t>(grid.index_of(p))];
    if (slot < 0) continue;
    const float score = normals[static_cast<std::size_t>(slot)].dot(p.head<2>());
    if (score > best_score[static_cast<std::size_t>(slot)]) {
      best_score[static_cast<std::size_t>(slot)] = score;
      best[static_cast<std::size_t>(slot)] = p.head<2>();
    }
  }

  // A Douglas-Peucker pass at a quarter cell takes out most of the zig-zag between
  // neighbouring cells' points; a whole cell would cut corners inside the hull.
  std::vector<cv::Point2f> snapped;
  snapped.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = std::isfinite(best_score[i]) ? best[i].cast<double>() : centers[i];
    const cv::Point2f q(static_cast<float>(p.x()), static_cast<float>(p.y()));
    if (snapped.empty() || q != snapped.back()) snapped.push_back(q);
  }
  while (snapped.size() > 1 && snapped.front() == snapped.back()) snapped.pop_back();
  snapped = bridge_small_dents(snapped, alpha_m);
  std::vector<cv::Point2f> simplified;
  cv::approxPolyDP(snapped, simplified, 0.25 * cell_m_, true);

  Polygon2 polygon;
  polygon.reserve(simplified.size());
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
