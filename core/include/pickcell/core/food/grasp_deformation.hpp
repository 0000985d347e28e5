#pragma once
// The grasp deformation of the three-finger gripper (the food paper,
// "Grasping under constraints"), simulated on a measured outline.
//
// The gripper: three fingers at 120° that close together about the grasp
// centre, binary, driven by one air piston: they share one radius and close
// until the product's resistance balances the drive force. Each finger meets
// the outline along its ray at its reach r_k; pressed in to the common closed
// radius r_c it indents the soft product by r_k − r_c and pushes with its
// contact stiffness, k (r_k − r_c). A fingertip whose axis lies within the
// friction cone about the contact normal sticks, and its force acts along its
// axis, through the grasp centre. One outside the cone slides along the
// surface; its force lies on the cone's edge, and the finger bends (dθ_f).
//
// The fingers' forces summed are the imbalance force: zero when the three
// reach equally far (the off-line grasp, grasp_vector.hpp), and the push a
// product off its standard size gets. Their moment about the product's centre
// of mass is what turns it (sticking fingers' forces all pass through the
// grasp centre, so about that point the moment is nil unless a finger slides).
//
// A grasp is infeasible when a fingertip lands outside the grasp ring
// (r0 − Δr01 .. r0 + Δr02), when a finger's axis leaves the friction cone, or
// when a finger does not touch at all.

#include <array>
#include <string>

#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/food/grasp_vector.hpp"

namespace pickcell::food {

/// The gripper's settings (recipe fields).
struct ThreeFingerGripper {
  double ring_radius_m = 0.035;        ///< r0, the designated fingertip radius
  double ring_inner_tol_m = 0.010;     ///< Δr01
  double ring_outer_tol_m = 0.012;     ///< Δr02
  double friction = 0.8;               ///< μ, rubber fingertip on wet food
  double drive_force_n = 12.0;         ///< the piston's closing force, all three fingers
  double finger_speed_m_per_s = 0.25;  ///< the binary drive's striking speed
  double finger_mass_kg = 0.03;        ///< each finger's moving mass
  /// Sideways bending stiffness of a finger (N per radian of deflection).
  double finger_bending_n_per_rad = 40.0;
};

/// What the product brings to the contact (recipe fields).
struct ProductMechanics {
  double contact_stiffness_n_per_m = 1200.0;  ///< indentation stiffness of its edge
  double vulnerability_n = 15.0;              ///< the contact force that damages it
};

/// A product's own mechanics: the burger's stiffness makes the paper's 2.3 N
/// of y imbalance at a 7% short axis; the others are of that order.
ProductMechanics standard_mechanics(FoodProduct product);

/// The gripper set up for a product: its ring r0 the standard grasp's reach.
ThreeFingerGripper standard_gripper(const ProductGrasp& standard_grasp);

/// Throws InvalidInput naming the field of the first bad setting.
void validate(const ThreeFingerGripper& gripper);
void validate(const ProductMechanics& mechanics);

/// One finger of a simulated grasp.
struct FingerContact {
  Vec2 point = Vec2::Zero();      ///< where it meets the outline
  Vec2 normal_in = Vec2::Zero();  ///< the outline's inward normal there
  double reach_m = 0.0;           ///< r_k, from the grasp centre
  double d_r_m = 0.0;             ///< r_k − r0 (Fig. 14's d_r)
  double dtheta_c_rad = 0.0;      ///< contact normal against the finger's axis
  double dtheta_f_rad = 0.0;      ///< sideways deflection of the finger
  double initial_force_n = 0.0;   ///< the strike: v √(k m)
  double steady_force_n = 0.0;    ///< once closed
  bool touches = false;
  bool in_ring = false;
  bool in_cone = false;
};

struct GraspDeformation {
  std::array<FingerContact, 3> fingers;
  double closed_radius_m = 0.0;  ///< r_c
  Vec2 force_n = Vec2::Zero();   ///< imbalance on the product, the outline's frame
  /// About the product's centre of mass, from +x towards +y.
  double moment_nm = 0.0;
  bool feasible = false;
  std::string infeasible;  ///< why not, in words
  /// The largest contact force, initial or steady, over the product's vulnerability.
  double risk_index = 0.0;
};

/// Simulates the grasp `grasp` (its origin the centre, its angle the first
/// finger's direction) on `outline_m` (metres).
GraspDeformation simulate_grasp(const Polygon2& outline_m, const PlanarVector& grasp,
                                const ThreeFingerGripper& gripper,
                                const ProductMechanics& mechanics);

}  // namespace pickcell::food
