#pragma once
// Two touching products as one region (the food issue, §2: products arrive
// "sometimes touching"): the region is cut in two along its neck.
//
// Where two convex products meet, their union's outline turns inwards: the
// two concave corners of the outline are where the products' own outlines
// cross, and the chord between them is where one ends and the other begins.
// The cut is the chord between two of the outline's deepest concavities
// (convexity defects against the convex hull) that is short against how deep
// they are, and that leaves two parts each of a plausible product's area.
// Each end sits at its concavity's sharpest inward corner (where the two
// outlines cross), not merely its point farthest from the hull, which slides
// along a straight flank. When only one side of the contact turns in deeply
// (a fillet's blunt head or thin tail pressed on a straight flank), the cut
// runs from that concavity to the nearest sharp inward corner across, however
// shallow: the nearest point across lies on the flank, and a cut there gave a
// fillet's parts 3-7 mm off. Only where the side across has no corner at all
// (a straight edge on a curve) does the cut run to the nearest point.
//
// Why not a distance transform and watershed: its seeds are the distance
// map's maxima, and an elongated product (a fillet, a trapezoid) with a
// rough edge has a ridge of them, not one; the cut through the concavities
// needs no seeds, gives exactly two parts, and costs one pass over the
// outline instead of two over the region's pixels.
//
// A split is refused, and the region reported as unsplit, when
//  - it holds more than two products' worth of area (three or more touching:
//    their cuts are not one chord; the robot cannot take them apart either),
//  - its outline has no concavity deep enough to be a neck (two flat sides
//    pressed together leave a region with no waist),
//  - no cut leaves two parts of a plausible product's area.

#include <opencv2/core.hpp>
#include <string_view>
#include <vector>

#include "pickcell/core/food/product_blobs.hpp"

namespace pickcell::food {

/// Why a region too large for one product was not cut in two.
enum class SplitRefusal {
  kNone,
  kMoreThanTwo,       ///< area beyond two products': a clump of three or more
  kNoNeck,            ///< no concavity deep enough to cut at
  kPartsImplausible,  ///< every cut leaves a part too small or too large
  kSplitOff,          ///< the settings turn splitting off
};

/// "more_than_two", "no_neck", "parts_implausible", "split_off" ("none" for kNone).
std::string_view to_string(SplitRefusal refusal);

/// The sizes a split works against, in pixels of area.
struct SplitLimits {
  double standard_area_px = 0.0;  ///< one standard product
  double min_part_px = 0.0;       ///< a part smaller is a fragment, not a product
  double max_part_px = 0.0;       ///< a part larger is not one product
  double max_region_px = 0.0;     ///< a region larger holds more than two
};

struct SplitResult {
  std::vector<Blob> parts;  ///< two, or none when refused
  SplitRefusal refusal = SplitRefusal::kNone;
};

/// Cuts `region` (a blob from find_blobs on an image of `frame` size) into the
/// two products it holds. A concavity counts as a neck when it is at least
/// 8% of the standard product's size (the square root of its area) deep,
/// several times the edge's roughness. Throws InvalidInput for limits that
/// are not positive and ordered.
SplitResult split_touching_pair(const Blob& region, const SplitLimits& limits, cv::Size frame);

}  // namespace pickcell::food
