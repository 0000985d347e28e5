// libFuzzer: any bytes as a small grey frame for the food cell's vision. The
// first byte picks the width (4 to 67 pixels), the rest are the pixels, row
// by row. Every product and threshold is tried, with bounds from the
// histogram and from the frame's first two pixels, with any region taken for
// a product and with the cell's area shares (two products' worth of region
// cut at its neck, larger ones reported unsplit): the vision must find
// products or refuse with InvalidInput, never crash, and what it reports
// must be finite and inside the frame.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace {

using namespace pickcell::food;

constexpr FoodProduct kProducts[] = {FoodProduct::kBurger, FoodProduct::kTrapezoid,
                                     FoodProduct::kFillet, FoodProduct::kChickenBreast};

/// The off-line stage, once: it is the same for every frame.
const ProductGrasp& grasp_of(int i) {
  static const ProductGrasp grasps[] = {standard_grasp(kProducts[0]), standard_grasp(kProducts[1]),
                                        standard_grasp(kProducts[2]), standard_grasp(kProducts[3])};
  return grasps[i];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int cols = 4 + data[0] % 64;
  const int rows = static_cast<int>((size - 1) / cols);
  if (rows < 1) return 0;
  cv::Mat grey(rows, cols, CV_8UC1);
  for (int i = 0; i < rows * cols; ++i) grey.data[i] = data[1 + i];
  for (int k = 0; k < 8; ++k) {
    VisionSettings settings;
    settings.product = kProducts[k % 4];
    settings.px_per_m = 100.0;  // small products: a few pixels of area
    if (k < 4) {
      // Any region is a product.
      settings.min_area_share = 0.01;
      settings.max_area_share = 10.0;
    } else {
      // The cell's shares: regions of two products' area are cut at their neck.
      settings.min_area_share = 0.3;
    }
    for (int given = 0; given < 2; ++given) {
      if (given) {
        const int a = grey.data[0], b = grey.data[cols * rows - 1];
        settings.bounds = GreyBounds{std::min(a, b), std::max(a, b)};
      }
      try {
        const VisionResult r = find_products(grey, settings, grasp_of(k % 4));
        if (r.bounds.lower < 0 || r.bounds.upper > 255 || r.bounds.lower > r.bounds.upper)
          std::abort();
        for (const FoundProduct& p : r.products) {
          const auto& o = p.inertia_px.origin;
          if (!o.allFinite() || !std::isfinite(p.inertia_px.angle_rad) ||
              !p.grasp_px.origin.allFinite() || o.x() < -1 || o.y() < -1 || o.x() > cols ||
              o.y() > rows || !(p.area_px > 0))
            std::abort();
        }
        for (const UnsplitRegion& u : r.unsplit)
          if (!u.centroid_px.allFinite() || !(u.area_px > 0) || u.reason == SplitRefusal::kNone)
            std::abort();
      } catch (const pickcell::InvalidInput&) {
      }
    }
  }
  return 0;
}
