#pragma once
// The light on the belt across a frame, and the frame flattened by it (the
// food issue, §2: fluorescent light "with gradients").
//
// Why flatten before the histogram: under lamps hung to one side the bare
// belt's grey spans a quarter of its level across the frame, and a product's
// grey follows the same light (what reaches the camera is the light times
// the product's reflectance, or times its transmittance on a light table).
// In the frame's histogram the belt's dark end then overlaps the product's
// bright end (a textured product on the lit side), and no pair of bounds
// keeps the one and drops the other: a fillet on the lit side lost its
// bright, thin tail to the upper bound and was measured 2.5 mm off. Divided
// by the light, the belt is one narrow mode and the product another at its
// reflectance ratio, whatever the gradient; the double-bound threshold of the
// paper then holds across the whole frame.
//
// The light is a quadratic surface in the image's coordinates fitted to the
// bare belt: the frame is averaged over 16 × 16 px cells, those a first
// threshold of the frame as it is finds product in are left out, and the fit keeps
// the cells whose grey lies within a few per cent of it, refitted until they
// settle (a plane on the border's cells first; the products, darker or
// lighter than the belt by far more, fall out; so do products cut by the
// border). A lamp's falloff and a lens's vignetting are smooth over a frame:
// a quadratic takes in a linear gradient and a radial falloff (their product
// to within a per cent), and with six terms over hundreds of cells it cannot
// bend into a product's. A cubic could, where products crowd one side of the
// frame and leave it few belt cells: it swung there and the flattened belt
// saturated. Where the belt is hidden the fit is an extrapolation, so the
// flattening holds the light within the range it has over the belt's cells.

#include <array>
#include <opencv2/core.hpp>
#include <optional>

namespace pickcell::food {

/// The belt's grey across a frame. Its terms are in the frame's own
/// coordinates (u, v from −½ to ½): a light fitted to the frame at a smaller
/// size holds for the frame at its own.
struct BeltLight {
  /// grey ≈ Σ c_k m_k(u, v), the monomials 1, u, v, u², uv, v² of
  /// u = (x + 0.5)/cols − 0.5 and v = (y + 0.5)/rows − 0.5 (pixel x, y).
  std::array<double, 6> coeffs{};
  /// The fit's least and greatest over the belt's cells: flattening holds it
  /// within them.
  double low = 0.0, high = 0.0;
  double level = 0.0;  ///< the belt's mean grey over the frame: flattening brings it there
  int belt_cells = 0;  ///< the cells the fit rests on
  int cells = 0;       ///< the cells of the frame
};

/// The belt's grey at pixel (x, y) of a cols × rows frame (held within
/// [low, high] when those are set).
double belt_grey(const BeltLight& light, double x, double y, int cols, int rows);

/// The light fitted to the bare belt of `grey` (CV_8UC1). `not_belt`, when
/// given (CV_8UC1, the frame's size, non-zero where a first threshold found
/// product), keeps the cells it marks out of the fit from the start: with
/// products crowding one side of the frame the trimming alone took the
/// few belt cells left there for outliers and the fit swung. Nothing when
/// the frame has fewer than 6 cells a side, when less than a fifth of its
/// cells are bare belt, when the border's unmasked cells are mostly not, or
/// when the fit is not a plausible light (not positive over the frame, or
/// its darkest point below a quarter of its brightest). Throws InvalidInput
/// for an image that is not 8-bit grey or a mask of another type or size.
std::optional<BeltLight> estimate_belt_light(const cv::Mat& grey,
                                             const cv::Mat& not_belt = cv::Mat());

/// grey × level / light at each pixel (the light held within [low, high]), rounded and saturated
/// (CV_8UC1, the size of `grey`): the frame as an evenly lit belt at the light's level would show
/// it. Throws InvalidInput for an image that is not 8-bit grey, or a light that is not positive.
cv::Mat flatten(const cv::Mat& grey, const BeltLight& light);

}  // namespace pickcell::food
