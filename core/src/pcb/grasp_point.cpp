#include "pickcell/core/pcb/grasp_point.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {

cv::Mat segment_board(const cv::Mat& bgr, const cv::Scalar& background_bgr, double threshold) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InvalidInput("the board image must be 8-bit BGR");
  // City-block colour distance: one pass in 8 bits, and as good as Euclidean
  // for a board against a plain table or belt.
  cv::Mat diff, dist;
  cv::absdiff(bgr, background_bgr, diff);
  cv::transform(diff, dist, cv::Matx13f(1.0f, 1.0f, 1.0f));
  cv::Mat mask;
  cv::compare(dist, threshold, mask, cv::CMP_GT);
  // Opening removes speckle that would start contours of its own.
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  return mask;
}

namespace {

/// The largest outer contour of the mask, every point of it; empty for an empty mask.
std::vector<cv::Point> largest_contour(const cv::Mat& mask) {
  if (mask.empty()) return {};
  if (mask.type() != CV_8UC1)
    throw InvalidInput("the segmentation mask must be 8-bit, one channel");
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat work = mask.clone();  // findContours may modify its input on older OpenCV
  cv::findContours(work, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t best = contours.size();
  double best_area = -1.0;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {
      best_area = a;
      best = i;
    }
  }
  if (best == contours.size()) return {};
  return std::move(contours[best]);
}

}  // namespace

std::optional<Vec2> contour_mean_px(const cv::Mat& mask) {
  const std::vector<cv::Point> contour = largest_contour(mask);
  if (contour.empty()) return std::nullopt;
  Vec2 sum = Vec2::Zero();
  for (const cv::Point& p : contour) sum += Vec2(p.x, p.y);
  return sum / static_cast<double>(contour.size());
}

std::vector<Vec2> board_outline_px(const cv::Mat& mask, std::size_t max_points) {
  if (max_points < 3) throw InvalidInput("an outline needs at least 3 points");
  const std::vector<cv::Point> contour = largest_contour(mask);
  std::vector<cv::Point> simple = contour;
  for (double tolerance_px = 0.5; simple.size() > max_points; tolerance_px *= 2.0)
    cv::approxPolyDP(contour, simple, tolerance_px, true);
  std::vector<Vec2> out;
  out.reserve(simple.size());
  for (const cv::Point& p : simple) out.emplace_back(p.x, p.y);
  return out;
}

double board_area_m2(const cv::Mat& mask, const PlaneCalibration& calibration) {
  const std::vector<cv::Point> contour = largest_contour(mask);
  if (contour.empty()) return 0.0;
  // A board cut by the image's edge is not wholly seen: its area is unknown.
  const cv::Rect box = cv::boundingRect(contour);
  if (box.x <= 0 || box.y <= 0 || box.x + box.width >= mask.cols || box.y + box.height >= mask.rows)
    return 0.0;
  const cv::Matx23d& a = calibration.pixel_to_base_m;
  // A pixel's area in the base plane: the determinant of the linear part.
  const double m2_per_px = std::abs(a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0));
  return cv::contourArea(contour) * m2_per_px;
}

Vec2 pixel_to_base(const PlaneCalibration& c, const Vec2& uv) {
  const cv::Matx23d& a = c.pixel_to_base_m;
  return Vec2(a(0, 0) * uv.x() + a(0, 1) * uv.y() + a(0, 2),
              a(1, 0) * uv.x() + a(1, 1) * uv.y() + a(1, 2));
}

}  // namespace pickcell::pcb
