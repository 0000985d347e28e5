#include "pickcell/core/food/product_split.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

/// A concavity of the outline: its deepest point and how far it lies inside
/// the convex hull.
struct Concavity {
  int index = 0;
  double depth_px = 0.0;
};

/// The neck is this deep at least, as a share of the product's size.
constexpr double kNeckDepthShare = 0.08;
/// The cut's ends lie at least this share of the outline apart both ways
/// round, so that each part has an outline of its own.
constexpr double kMinChainShare = 0.15;
/// A cut's end is sought among the concavity's points at least this share
/// of its deepest point's depth.
constexpr double kCornerDepthShare = 0.5;
/// An inward turn this sharp is a corner where two outlines cross.
constexpr double kCornerTurnRad = 0.5;
/// A corner across is taken over the nearest point when at most this much
/// farther.
constexpr double kCornerReach = 4.0;

/// How far the outline turns inwards at each point, over `step` points
/// either side (radians, positive where concave): the sharp inward corners
/// are where two products' outlines cross.
std::vector<double> inward_turns(const std::vector<cv::Point>& contour) {
  const int n = static_cast<int>(contour.size());
  const int step = std::max(2, n / 150);
  const double orientation = cv::contourArea(contour, true) > 0.0 ? 1.0 : -1.0;
  std::vector<double> turns(n);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p = contour[i];
    const cv::Point2d before = p - cv::Point2d(contour[(i - step + n) % n]);
    const cv::Point2d after = cv::Point2d(contour[(i + step) % n]) - p;
    turns[i] = -orientation * std::atan2(before.x * after.y - before.y * after.x,
                                         before.x * after.x + before.y * after.y);
  }
  return turns;
}

std::vector<Concavity> concavities(const std::vector<cv::Point>& contour,
                                   const std::vector<double>& turns, double min_depth_px) {
  std::vector<int> hull;
  cv::convexHull(contour, hull, false, false);
  std::sort(hull.begin(), hull.end());
  hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
  std::vector<Concavity> found;
  const int n = static_cast<int>(contour.size());
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const int a = hull[k];
    const int b = k + 1 < hull.size() ? hull[k + 1] : hull[0] + n;
    if (b - a < 2) continue;
    const cv::Point2d pa = contour[a], pb = contour[b % n];
    const cv::Point2d ab = pb - pa;
    const double len = std::hypot(ab.x, ab.y);
    if (len < 1e-9) continue;
    Concavity deepest{a, 0.0};
    for (int i = a + 1; i < b; ++i) {
      const cv::Point2d p = contour[i % n];
      const double depth = std::abs(ab.x * (p.y - pa.y) - ab.y * (p.x - pa.x)) / len;
      if (depth > deepest.depth_px) deepest = {i % n, depth};
    }
    if (deepest.depth_px < min_depth_px) continue;
    // The hull's depth peaks where the outline is farthest from the hull's
    // edge, which slides along a straight flank pressed on its neighbour;
    // the products' outlines cross at the concavity's sharpest inward
    // corner, so the cut's end moves there (among the defect's deep points).
    double sharpest = 0.0;
    int at = deepest.index;
    for (int i = a + 1; i < b; ++i) {
      const cv::Point2d p = contour[i % n];
      const double depth = std::abs(ab.x * (p.y - pa.y) - ab.y * (p.x - pa.x)) / len;
      if (depth >= kCornerDepthShare * deepest.depth_px && turns[i % n] > sharpest)
        sharpest = turns[i % n], at = i % n;
    }
    deepest.index = at;
    found.push_back(deepest);
  }
  return found;
}

/// The outline from index `from` to `to` (inclusive), going forwards.
std::vector<cv::Point> chain(const std::vector<cv::Point>& contour, int from, int to) {
  const int n = static_cast<int>(contour.size());
  std::vector<cv::Point> out;
  for (int i = from;; i = (i + 1) % n) {
    out.push_back(contour[i]);
    if (i == to) break;
  }
  return out;
}

/// One part as a blob: the chain closed by the cut, its area the pixels
/// inside plus half the chain's boundary pixels (the cut adds none), as
/// find_blobs counts a whole region.
Blob part_blob(std::vector<cv::Point> points, cv::Size frame) {
  Blob blob;
  blob.area_px = cv::contourArea(points) + 0.5 * static_cast<double>(points.size()) + 0.5;
  blob.box_px = cv::boundingRect(points);
  const cv::Rect& b = blob.box_px;
  blob.touches_border =
      b.x == 0 || b.y == 0 || b.x + b.width == frame.width || b.y + b.height == frame.height;
  blob.moments = cv::moments(points);
  blob.contour_px.reserve(points.size());
  for (const cv::Point& p : points) blob.contour_px.emplace_back(p.x, p.y);
  return blob;
}

/// The cut from contour[i] to contour[j], if it leaves two parts of a
/// product's area: the parts, else nothing.
bool try_cut(const std::vector<cv::Point>& contour, int i, int j, const SplitLimits& limits,
             cv::Size frame, std::vector<Blob>& parts) {
  const int n = static_cast<int>(contour.size());
  if (i > j) std::swap(i, j);
  const int min_chain = std::max(3, static_cast<int>(kMinChainShare * n));
  if (j - i < min_chain || n - (j - i) < min_chain) return false;
  // The cut must run inside the region (sampled along it): one that leaves
  // it would make parts whose outlines cross themselves.
  const cv::Point2f from(contour[i]), to(contour[j]);
  for (int k = 1; k < 8; ++k)
    if (cv::pointPolygonTest(contour, from + (to - from) * (k / 8.0f), false) < 0.0) return false;
  Blob a = part_blob(chain(contour, i, j), frame);
  Blob b = part_blob(chain(contour, j, i), frame);
  for (const Blob* p : {&a, &b}) {
    if (p->area_px < limits.min_part_px || p->area_px > limits.max_part_px ||
        !(std::abs(p->moments.m00) > 0.0))
      return false;
    // A part's outline that still crosses itself (a ragged, pixel-thin
    // region) has lobes of either sign, and a centre of mass outside it.
    const double cx = p->moments.m10 / p->moments.m00, cy = p->moments.m01 / p->moments.m00;
    const cv::Rect& box = p->box_px;
    if (!(cx >= box.x && cy >= box.y && cx <= box.x + box.width - 1 &&
          cy <= box.y + box.height - 1))
      return false;
  }
  parts = {std::move(a), std::move(b)};
  return true;
}

struct Cut {
  int i = 0, j = 0;
  double score = 0.0;  ///< the cut's length over the concavities' depth: lower is a neck
};

}  // namespace

std::string_view to_string(SplitRefusal refusal) {
  switch (refusal) {
    case SplitRefusal::kNone:
      return "none";
    case SplitRefusal::kMoreThanTwo:
      return "more_than_two";
    case SplitRefusal::kNoNeck:
      return "no_neck";
    case SplitRefusal::kPartsImplausible:
      return "parts_implausible";
    case SplitRefusal::kSplitOff:
      return "split_off";
  }
  return "none";
}

SplitResult split_touching_pair(const Blob& region, const SplitLimits& limits, cv::Size frame) {
  if (!(limits.standard_area_px > 0.0 && limits.min_part_px > 0.0 &&
        limits.min_part_px < limits.max_part_px && limits.max_part_px <= limits.max_region_px))
    throw InvalidInput("the split's area limits must be positive and ordered");
  SplitResult result;
  if (region.area_px > limits.max_region_px) {
    result.refusal = SplitRefusal::kMoreThanTwo;
    return result;
  }
  std::vector<cv::Point> contour;
  contour.reserve(region.contour_px.size());
  for (const Vec2& p : region.contour_px)
    contour.emplace_back(static_cast<int>(std::lround(p.x())),
                         static_cast<int>(std::lround(p.y())));
  const double min_depth_px = kNeckDepthShare * std::sqrt(limits.standard_area_px);
  // Fewer than 8 points outline no two products (and leave no room for the
  // turn's span of points either side).
  const std::vector<double> turns =
      contour.size() >= 8 ? inward_turns(contour) : std::vector<double>{};
  const std::vector<Concavity> necks =
      contour.size() >= 8 ? concavities(contour, turns, min_depth_px) : std::vector<Concavity>{};
  if (necks.empty()) {
    result.refusal = SplitRefusal::kNoNeck;
    return result;
  }
  // Candidate cuts: between two concavities, and from each concavity to the
  // nearest point of the outline across (the other side may be straight).
  std::vector<Cut> cuts;
  const int n = static_cast<int>(contour.size());
  const int min_chain = std::max(3, static_cast<int>(kMinChainShare * n));
  const auto length = [&](int i, int j) {
    return std::hypot(double(contour[i].x - contour[j].x), double(contour[i].y - contour[j].y));
  };
  for (std::size_t a = 0; a < necks.size(); ++a) {
    for (std::size_t b = a + 1; b < necks.size(); ++b)
      cuts.push_back(
          {necks[a].index, necks[b].index,
           length(necks[a].index, necks[b].index) / (necks[a].depth_px + necks[b].depth_px)});
    int nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const int apart = std::abs(k - necks[a].index);
      if (std::min(apart, n - apart) < min_chain) continue;
      const double d = length(necks[a].index, k);
      if (d < best) best = d, nearest = k;
    }
    // Where the products' outlines cross on the side across, the outline
    // turns inwards at a corner even when it hardly leaves the hull (a
    // blunt head or a tail pressed on a flank): the cut runs to the nearest
    // such corner if it is about as near as the nearest point, else to that
    // point (a straight edge across has no corner).
    int corner = -1;
    double corner_len = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const int apart = std::abs(k - necks[a].index);
      if (std::min(apart, n - apart) < min_chain) continue;
      if (turns[k] < kCornerTurnRad || turns[k] < turns[(k + 1) % n] ||
          turns[k] < turns[(k - 1 + n) % n])
        continue;
      const double d = length(necks[a].index, k);
      if (d < corner_len) corner_len = d, corner = k;
    }
    if (corner >= 0 && corner_len <= kCornerReach * best) nearest = corner, best = corner_len;
    // The side across has no depth of its own.
    if (nearest >= 0) cuts.push_back({necks[a].index, nearest, best / necks[a].depth_px});
  }
  std::sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.score < y.score; });
  for (const Cut& c : cuts)
    if (try_cut(contour, c.i, c.j, limits, frame, result.parts)) return result;
  result.refusal = SplitRefusal::kPartsImplausible;
  return result;
}

}  // namespace pickcell::food
