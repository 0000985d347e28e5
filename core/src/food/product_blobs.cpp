#include "pickcell/core/food/product_blobs.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {

std::vector<Blob> find_blobs(const cv::Mat& binary, double min_area_px) {
  if (binary.empty() || binary.type() != CV_8UC1)
    throw InvalidInput("the binary image must be a non-empty 8-bit one-channel image");
  // The outer boundaries alone: a border-following pass touches each pixel
  // once and then only the boundaries, several times cheaper than labelling
  // every pixel (connectedComponentsWithStats). Holes in a product (texture
  // outside the grey bounds) do not split or shrink it.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<Blob> blobs;
  for (auto& contour : contours) {
    // The pixels inside and on the boundary, by Pick's theorem on the lattice
    // polygon through the boundary pixels' centres: A + B/2 + 1.
    const double polygon_area = cv::contourArea(contour);
    const double area = polygon_area + 0.5 * static_cast<double>(contour.size()) + 1.0;
    if (area < min_area_px) continue;
    Blob blob;
    blob.area_px = area;
    blob.box_px = cv::boundingRect(contour);
    const cv::Rect& b = blob.box_px;
    blob.touches_border =
        b.x == 0 || b.y == 0 || b.x + b.width == binary.cols || b.y + b.height == binary.rows;
    // Green's theorem over the boundary: the moments of the shape it encloses,
    // as a product model's outline gives them off-line. A region thinner than
    // two pixels encloses nothing and has none.
    blob.moments = cv::moments(contour);
    if (!(std::abs(blob.moments.m00) > 0.0)) continue;
    blob.contour_px.reserve(contour.size());
    for (const cv::Point& p : contour) blob.contour_px.emplace_back(p.x, p.y);
    blobs.push_back(std::move(blob));
  }
  std::sort(blobs.begin(), blobs.end(),
            [](const Blob& a, const Blob& b) { return a.area_px > b.area_px; });
  return blobs;
}

}  // namespace pickcell::food
