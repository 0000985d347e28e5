#pragma once
// Double-bound thresholding (the food paper, "Binary imaging"): a pixel is 1
// when its grey level lies between a lower and an upper bound. The bounds come
// from the recipe, or from the image's histogram: the product's mode, bounded
// by the valleys either side of it.

#include <array>
#include <opencv2/core.hpp>
#include <optional>

namespace pickcell::food {

/// Inclusive grey-level bounds of the product's pixels.
struct GreyBounds {
  int lower = 0;
  int upper = 255;
};

/// 255 where lower <= grey <= upper, else 0 (CV_8U, the size of `grey`).
/// Throws InvalidInput unless `grey` is a non-empty CV_8UC1 image and
/// 0 <= lower <= upper <= 255.
cv::Mat binarize(const cv::Mat& grey, GreyBounds bounds);

/// Throws InvalidInput unless `grey` is a non-empty 8-bit one-channel image
/// (what every grey-image step here takes).
void check_grey(const cv::Mat& grey);

/// A 256-bin grey-level histogram.
using GreyHistogram = std::array<double, 256>;

/// The histogram of `grey` (CV_8UC1); of its border pixels only when
/// `border_only` (what the background looks like: products cut by the border
/// are few against the belt all round).
GreyHistogram grey_histogram(const cv::Mat& grey, bool border_only = false);

/// The product's bounds from the histogram: the background is the run of
/// levels about the border's highest mode where the border's histogram stays
/// above a tenth of it (a belt lit unevenly spreads over several modes,
/// joined; a product the border cuts adds levels of its own, apart, that
/// are not the belt's); the product is
/// the highest other mode with the other modes next to it up to the
/// background's (products under a lamp gradient spread over several), and
/// its bounds are the valleys either side (the histogram's end where no
/// valley lies beyond). A product mode is never merged into the background's,
/// however shallow the valley between. Nothing when no mode is left.
std::optional<GreyBounds> bounds_from_histogram(const cv::Mat& grey);

}  // namespace pickcell::food
