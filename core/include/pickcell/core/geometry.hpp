#pragma once
// Small geometric vocabulary shared by the planners. Everything is SI (metres,
// radians). Poses are Eigen isometries named X_<frame>_<body>: the pose of
// <body> expressed in <frame>.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace pickcell {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Pose = Eigen::Isometry3d;

/// A closed polygon in a plane, vertices in order, the last not repeating the first.
using Polygon2 = std::vector<Vec2>;

/// Signed area (positive for counter-clockwise vertices).
double signed_area(const Polygon2& polygon);

/// Even-odd point-in-polygon test; points on an edge count as either.
bool contains(const Polygon2& polygon, const Vec2& point);

/// Perimeter length of the closed polygon.
double perimeter(const Polygon2& polygon);

/// Points every `spacing_m` along the closed polygon, starting at its vertex of
/// largest x (a start that does not depend on where the polygon's list begins).
/// The spacing is adjusted so the points close evenly around the perimeter.
Polygon2 resample(const Polygon2& polygon, double spacing_m);

/// Area of intersection over area of union of two simple polygons, by rasterising
/// both on a grid of `cell_m`. Used to compare edge models.
double polygon_iou(const Polygon2& a, const Polygon2& b, double cell_m = 0.001);

/// Pose from a rotation about the local y axis by `angle_rad`, applied in the frame of `X`.
Pose rotated_about_local_y(const Pose& X, double angle_rad);

/// Pose translated by `distance_m` along its own z axis.
Pose translated_along_local_z(const Pose& X, double distance_m);

}  // namespace pickcell
