#pragma once
// The adaptive grasp (the food paper's future work: "correcting the grasp
// vector from the on-line shape"). The fixed deviation vector V_d puts the
// three fingers where they balance on the standard product; on a product off
// its size they deform the grasp (grasp_deformation). This searches, on the
// outline the camera measured, the grasp centre within a few millimetres and
// the first finger's angle within a few degrees of the fixed vector's grasp
// for the smallest imbalance, among the grasps the gripper can make: every
// fingertip on the grasp ring, every finger within its friction cone, all
// three touching (simulate_grasp's feasibility).
//
// The imbalance is weighed as one force, √(|F|² + (M/ρ)²): the moment about
// the centre of mass counted as the force that, at the product's own radius
// ρ = √(area/π), turns it as much. So a newton of push and a newton of turn at
// the product's edge count the same, whatever the product's size.
//
// The search is a deterministic compass search over (x, y, θ) (steps of
// 1 mm and 1° halved down to 1/32 of them, the bounds never left), then one
// Newton step on the centre for the force, kept only when it is better and
// feasible. It starts from the fixed grasp and never returns a worse one.

#include "pickcell/core/food/grasp_deformation.hpp"

namespace pickcell::food {

/// How far from the fixed vector's grasp the search may go (a recipe could
/// set these; the defaults are the "a few mm, a few degrees").
struct AdaptiveSearch {
  double centre_range_m = 0.004;                ///< ± each axis about the fixed centre
  double angle_range_rad = 4.0 * M_PI / 180.0;  ///< ± about the fixed angle
};

/// Throws InvalidInput naming the first bad setting.
void validate(const AdaptiveSearch& search);

struct AdaptiveGrasp {
  PlanarVector grasp;              ///< the chosen grasp, the outline's frame
  Vec2 offset_m = Vec2::Zero();    ///< its centre less the fixed one's
  double turn_rad = 0.0;           ///< its angle less the fixed one's
  GraspDeformation deformation;    ///< the static grasp there
  double imbalance_n = 0.0;        ///< √(|F|² + (M/ρ)²) there
  double fixed_imbalance_n = 0.0;  ///< the same at the fixed grasp
  int evaluations = 0;             ///< grasps simulated
};

/// The imbalance measure of a simulated grasp on an outline of radius ρ.
double weighed_imbalance_n(const GraspDeformation& grasp, double product_radius_m);

/// Searches about `fixed` on `outline_m`. When nothing feasible beats the
/// fixed grasp it is returned as it is (offset 0, turn 0).
AdaptiveGrasp adaptive_grasp(const Polygon2& outline_m, const PlanarVector& fixed,
                             const ThreeFingerGripper& gripper, const ProductMechanics& mechanics,
                             const AdaptiveSearch& search = {});

}  // namespace pickcell::food
