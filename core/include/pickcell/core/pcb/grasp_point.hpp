#pragma once
// The initial grasp point (PCB paper, eq. 3): the empirical mean of the
// contour points of the board's segmentation mask. The paper segments with a
// trained detector; any mask will do here, and segment_board() is the simple
// colour segmentation that suffices for a plain table or belt.

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/ports/color_camera.hpp"

namespace pickcell::pcb {

/// Pixels whose colour differs from `background_bgr` by more than
/// `threshold` (summed over the channels, 0-765) belong to the board. CV_8U, 255 on the board.
/// Throws InvalidInput on an image that is not CV_8UC3.
cv::Mat segment_board(const cv::Mat& bgr, const cv::Scalar& background_bgr, double threshold);

/// (x0, y0) = mean of the points of the largest outer contour of `mask`
/// (CV_8U, non-zero = object), in pixels (u, v). Empty when the mask is empty.
/// Throws InvalidInput on a mask that is not CV_8UC1.
std::optional<Vec2> contour_mean_px(const cv::Mat& mask);

/// The largest outer contour of `mask` (as contour_mean_px picks it),
/// simplified (Douglas-Peucker, the tolerance doubled from half a pixel) to
/// at most `max_points` vertices, in pixels (u, v); what the console draws of
/// the board. Empty when the mask is empty. Throws InvalidInput on a mask
/// that is not CV_8UC1 or a `max_points` below 3.
std::vector<Vec2> board_outline_px(const cv::Mat& mask, std::size_t max_points);

/// The plan area (m²) of the largest outer contour of `mask` (as
/// contour_mean_px picks it), through the calibration's scale: the board as
/// the camera sees it, what its expected mass is reckoned from. 0 for an
/// empty mask, and for a contour that touches the image's edge (the board is
/// not wholly in view). Throws InvalidInput on a mask that is not CV_8UC1.
double board_area_m2(const cv::Mat& mask, const PlaneCalibration& calibration);

/// A pixel mapped to the robot base plane through the camera calibration.
Vec2 pixel_to_base(const PlaneCalibration& calibration, const Vec2& uv_px);

}  // namespace pickcell::pcb
