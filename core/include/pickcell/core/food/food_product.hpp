#pragma once
// The food cell's products as models (the food paper's oval chicken burger and
// trapezoidal fish portion, and a fish fillet and a chicken breast of our own):
// the outline of a product of given dimensions, in its own frame, in metres.
//
// Product frame: x along the product's length, y across it, z down into the
// belt, so a product lying top up has the handedness of a camera image (x
// right, y down). Every outline is symmetric about its x axis.

#include <string>
#include <string_view>

#include "pickcell/core/geometry.hpp"

namespace pickcell::food {

enum class FoodProduct {
  kBurger,     ///< an ellipse: length the major axis, width the minor
  kTrapezoid,  ///< length h, width the base b, narrow the short side b1
  kFillet,     ///< a fish fillet: a blunt, cut head, widest behind it, tapering straight to a thin
               ///< tail
  kChickenBreast,  ///< a teardrop, rounder and wider than the fillet
};

std::string_view to_string(FoodProduct product);
/// "burger", "trapezoid", "fillet", "chicken_breast"; throws InvalidInput
/// naming the accepted names.
FoodProduct food_product_from_string(std::string_view name);

/// A product's dimensions (m); `narrow_m` is the trapezoid's b1 only.
struct FoodDims {
  double length_m = 0.0;
  double width_m = 0.0;
  double narrow_m = 0.0;
};

/// The paper's standard sizes (burger 11.2 × 7.5 cm; trapezoid h 13.15 cm,
/// b 7.8 cm, b1 3 cm) and ours (fillet 19 × 6.2 cm, breast 15 × 9.5 cm).
FoodDims standard_dims(FoodProduct product);

/// Where the gripper's first finger points at the standard product, from its
/// inertia vector (the paper leaves an asymmetric grasp polygon's choice to
/// the operator): across the burger (its Fig. 16 imbalance is along y), 50°
/// on the trapezoid (no finger on its axis, so a change of b1 turns it, Fig.
/// 15, while every contact stays within a friction cone of 31°), and 60° on
/// the fillet and the breast: one finger on the blunt head, along the axis,
/// and two on the flanks at ±60° from V_I, towards the tail. On a long
/// product two fingers must meet its flanks, at 30° to their normals where
/// the flanks run parallel; on the fillet they meet them behind its widest
/// point, where the flanks converge towards the tail, so 23° (of μ 0.8's
/// 38.7° cone). No other angle's balanced grasp does better on either.
double grasp_finger_angle_rad(FoodProduct product);

/// The outline (counter-clockwise in the product frame, `points` vertices for
/// the curved ones) centred on its bounding box. Throws InvalidInput for
/// non-positive dimensions or a b1 not below b.
Polygon2 product_outline(FoodProduct product, const FoodDims& dims, int points = 96);

/// Area of a simple polygon (m² for an outline in metres).
double polygon_area(const Polygon2& polygon);

}  // namespace pickcell::food
