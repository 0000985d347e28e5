#pragma once
// The connected regions of a binary image, each with what the food cell
// measures on it: area, moments, outer contour, and whether the image border
// cuts it (such a product is measured again in the next frame).

#include <opencv2/core.hpp>
#include <vector>

#include "pickcell/core/geometry.hpp"

namespace pickcell::food {

/// One connected region of 1-pixels (8-connected), holes filled.
struct Blob {
  double area_px = 0.0;         ///< the pixels inside its outer boundary and on it
  cv::Rect box_px;              ///< the bounding box, image coordinates
  bool touches_border = false;  ///< a pixel on the image's edge
  /// Of the shape its outer boundary encloses (through the boundary pixels'
  /// centres), in image coordinates: what a model outline's moments are.
  cv::Moments moments;
  Polygon2 contour_px;  ///< the outer boundary (pixel centres)
};

/// The regions of `binary` (CV_8UC1, non-zero = 1) of at least `min_area_px`
/// pixels, largest first. Throws InvalidInput for an image of another type.
std::vector<Blob> find_blobs(const cv::Mat& binary, double min_area_px);

}  // namespace pickcell::food
