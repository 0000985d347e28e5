#include "pickcell/core/food/product_finder.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {

void validate(const VisionSettings& s) {
  if (!(s.px_per_m >= 100.0 && s.px_per_m <= 1e5))
    throw InvalidInput("the image scale must be 0.1 to 100 px/mm", "/px_per_m");
  if (!(s.min_area_share > 0.0 && s.min_area_share < 1.0))
    throw InvalidInput("min_area_share must be between 0 and 1", "/min_area_share");
  if (!(s.max_area_share > 1.0 && s.max_area_share <= 10.0))
    throw InvalidInput("max_area_share must be above 1 and at most 10", "/max_area_share");
  if (!(s.max_pair_share > 1.0 && s.max_pair_share <= 20.0))
    throw InvalidInput("max_pair_share must be above 1 and at most 20", "/max_pair_share");
  if (s.bounds &&
      (s.bounds->lower < 0 || s.bounds->upper > 255 || s.bounds->lower > s.bounds->upper))
    throw InvalidInput("the grey bounds must satisfy 0 <= lower <= upper <= 255", "/bounds");
}

ProductGrasp standard_grasp(FoodProduct product) {
  return offline_grasp(product_outline(product, standard_dims(product), 720),
                       grasp_finger_angle_rad(product));
}

VisionResult find_products(const cv::Mat& grey, const VisionSettings& settings,
                           const ProductGrasp& grasp) {
  validate(settings);
  VisionResult result;
  cv::Mat image = grey;
  if (settings.bounds) {
    result.bounds = *settings.bounds;
  } else {
    if (settings.flatten_light) {
      // The first threshold, on the frame as it is, says where the belt is
      // not (most of each product, if not all: enough to fit the light on
      // the belt's cells); the frame flattened by that light is thresholded
      // again, and that threshold is the vision's.
      // Both on the frame at half its size: the light is smooth, the mask
      // only has to mark most of each product, and a quarter of the pixels
      // keeps the frame within its millisecond (the light's terms are in
      // the frame's own coordinates, so they hold at full size).
      cv::Mat half, products;
      cv::resize(grey, half, cv::Size((grey.cols + 1) / 2, (grey.rows + 1) / 2), 0.0, 0.0,
                 cv::INTER_AREA);
      if (const auto first = bounds_from_histogram(half)) products = binarize(half, *first);
      if (const auto light = estimate_belt_light(half, products)) {
        image = flatten(grey, *light);
        result.flattened = true;
      }
    }
    const auto found = bounds_from_histogram(image);
    if (!found)
      throw InvalidInput(
          "the image's histogram has no product mode apart from the background; "
          "give the grey bounds");
    result.bounds = *found;
  }
  const cv::Mat binary = binarize(image, result.bounds);
  result.binary = binary;
  const double standard_px =
      polygon_area(product_outline(settings.product, standard_dims(settings.product))) *
      settings.px_per_m * settings.px_per_m;
  const auto add = [&](Blob& blob, bool split) {
    FoundProduct p;
    p.inertia_px = inertia_vector(blob.moments);
    p.grasp_px = online_grasp(p.inertia_px, grasp, settings.px_per_m);
    p.area_px = blob.area_px;
    p.touches_border = blob.touches_border;
    p.contour_px = std::move(blob.contour_px);
    p.split = split;
    result.products.push_back(std::move(p));
  };
  SplitLimits limits;
  limits.standard_area_px = standard_px;
  limits.min_part_px = settings.min_area_share * standard_px;
  limits.max_part_px = settings.max_area_share * standard_px;
  limits.max_region_px = std::max(settings.max_pair_share, settings.max_area_share) * standard_px;
  for (Blob& blob : find_blobs(binary, settings.min_area_share * standard_px)) {
    if (blob.area_px <= limits.max_part_px) {
      add(blob, false);
      continue;
    }
    SplitResult split;
    if (settings.split_touching)
      split = split_touching_pair(blob, limits, binary.size());
    else
      split.refusal = SplitRefusal::kSplitOff;
    if (split.parts.empty()) {
      UnsplitRegion u;
      u.centroid_px = {blob.moments.m10 / blob.moments.m00, blob.moments.m01 / blob.moments.m00};
      u.area_px = blob.area_px;
      u.touches_border = blob.touches_border;
      u.reason = split.refusal;
      result.unsplit.push_back(u);
      continue;
    }
    for (Blob& part : split.parts) add(part, true);
  }
  return result;
}

}  // namespace pickcell::food
