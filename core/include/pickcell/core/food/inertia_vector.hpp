#pragma once
// The inertia vector V_I (the food paper, "Inertia vector measurement"): its
// origin is a shape's centre of mass, its direction the axis of minimum
// inertia. The same code measures a blob in an image and a product model's
// outline, so the on-line and off-line vectors agree by construction.
//
// Angles are in the shape's own plane coordinates: for an image, x right and
// y down, measured from +x towards +y. The axis has two directions; the
// vector takes the one along which the shape's third moment is positive, that
// is, towards the side where its mass reaches farther (the narrow end of a
// trapezoid). A shape symmetric about its minor axis (an ellipse) has no
// preferred side; its direction is then either one, which a symmetric grasp
// does not mind.

#include <opencv2/imgproc.hpp>

#include "pickcell/core/geometry.hpp"

namespace pickcell::food {

/// An origin and a direction in a plane: the paper's vectors (V_I, V_g, V_r).
struct PlanarVector {
  Vec2 origin = Vec2::Zero();
  double angle_rad = 0.0;  ///< in [0, 2π)
  Vec2 direction() const;
};

/// The inertia vector of a shape from its moments (of a binary region or of a
/// polygon, cv::moments). Throws InvalidInput for a shape of no area.
PlanarVector inertia_vector(const cv::Moments& moments);

/// The inertia vector of a closed polygon.
PlanarVector inertia_vector(const Polygon2& outline);

/// `angle` brought into [0, 2π).
double wrap_angle(double angle_rad);

}  // namespace pickcell::food
