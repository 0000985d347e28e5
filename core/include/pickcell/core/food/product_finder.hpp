#pragma once
// The food cell's vision, one frame at a time: double-bound threshold, the
// connected regions, those of a plausible size for the product (a region of
// two products touching cut in two, product_split), and on each its inertia
// vector and the grasp vector that follows from it (eq. 1).

#include <optional>
#include <vector>

#include "pickcell/core/food/belt_light.hpp"
#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/food/grasp_vector.hpp"
#include "pickcell/core/food/grey_threshold.hpp"
#include "pickcell/core/food/product_blobs.hpp"
#include "pickcell/core/food/product_split.hpp"

namespace pickcell::food {

/// What the vision needs to know besides the image.
struct VisionSettings {
  FoodProduct product = FoodProduct::kBurger;
  /// The recipe's bounds, on the frame's own grey; found from the histogram
  /// when absent.
  std::optional<GreyBounds> bounds;
  /// Bounds from the histogram are found on the frame flattened by the
  /// belt's light (belt_light.hpp: a lamp gradient spreads the belt's grey
  /// over the product's), and the frame thresholded flattened. Off, or when
  /// no light can be fitted (too little bare belt), on the frame as it is.
  bool flatten_light = true;
  double px_per_m = 2000.0;  ///< the image scale on the belt plane
  /// A region is the product when its area is this share of the standard
  /// product's: smaller is debris or a fragment, larger is products touching.
  double min_area_share = 0.5;
  double max_area_share = 1.6;
  /// A region larger than max_area_share and up to this share of the
  /// standard product's area is taken for two products touching, and cut in
  /// two (product_split); larger ones hold three or more and are reported
  /// unsplit. At or below max_area_share, nothing is split.
  double max_pair_share = 2.6;
  /// Off: a region above max_area_share is reported unsplit (kSplitOff).
  bool split_touching = true;
};

/// Throws InvalidInput naming the first bad setting.
void validate(const VisionSettings& settings);

/// One product found in a frame.
struct FoundProduct {
  PlanarVector inertia_px;  ///< V_I^C, pixels, angle from +x towards +y
  PlanarVector grasp_px;    ///< V_g^C
  double area_px = 0.0;
  bool touches_border = false;  ///< cut by the border: measure it in the next frame
  Polygon2 contour_px;          ///< a split product's is closed by the cut (a straight edge)
  /// Cut from a region of two touching products: measured on its part of the
  /// region, so less exactly than a product lying free.
  bool split = false;
};

/// A region too large for one product that was not cut into two: not
/// graspable as it lies, and left out of the products.
struct UnsplitRegion {
  Vec2 centroid_px = Vec2::Zero();
  double area_px = 0.0;
  bool touches_border = false;
  SplitRefusal reason = SplitRefusal::kMoreThanTwo;
};

struct VisionResult {
  /// The bounds used, given or found: on the flattened frame's grey when
  /// `flattened` (the belt at its mean level over the frame), else on the
  /// frame's own.
  GreyBounds bounds;
  bool flattened = false;
  /// The binary image the products were found in (CV_8UC1, 255 within the
  /// bounds, the frame's size): what a display overlays on the frame.
  cv::Mat binary;
  std::vector<FoundProduct> products;
  std::vector<UnsplitRegion> unsplit;
};

/// The off-line stage for a product: its standard outline's grasp, the first
/// finger at grasp_finger_angle_rad from V_I.
ProductGrasp standard_grasp(FoodProduct product);

/// Finds the products in a grey frame (CV_8UC1). Throws InvalidInput when the
/// image is not a grey one, or when no bounds are given and the histogram
/// has no product mode.
VisionResult find_products(const cv::Mat& grey, const VisionSettings& settings,
                           const ProductGrasp& grasp);

}  // namespace pickcell::food
