#pragma once
// What happens to a product after the three fingers strike it (the food
// paper, "Grasp performance evaluation"): the imbalance force and moment of
// the deformed grasp shift and turn the product in a transition, until it is
// balanced again or slips out of the fingers; then the gripper lifts it, and
// the presence sensor on the gripper says whether it came along.
//
// The model, on the true outline at the executed grasp:
//  1. The strike (simulate_grasp): the coupled fingers close until the
//     product's indentations balance the drive; each finger's force, the
//     imbalance wrench (F, M) about the centre of mass. A fingertip outside
//     the grasp ring (landing on the product, or closed to its stop), or a
//     touching finger outside its friction cone, holds nothing.
//  2. The transition: the product moves by what the belt's Coulomb friction
//     (μ_b m g, its torque μ_b m g ρ with ρ the mean arm of a disc of the
//     product's area) cannot hold, against the grasp's stiffness (each
//     finger: k along its axis, the indentation; k_t across it, the finger's
//     bending in series with the product's shear under the tip, k/3 for a
//     nearly incompressible food), and the fingers close on it anew where it
//     now is; again, until it is balanced. A finger that did not touch at the
//     strike meets it on the way, or the product slips out between the other
//     two. Leaving the ring or a cone on the way, it slips out.
//  3. The strike brings the fingers in at full speed, so the way back to
//     balance is a step load on a damped spring-mass: it overshoots by
//     exp(-ζπ/√(1-ζ²)). At the peak each contact carries the fingers' push,
//     less the overshoot's unloading, and the bending of a tip that stuck
//     where it first touched and was carried along. A contact whose normal
//     load falls to zero, or whose force leaves its own friction cone (the
//     surface friction where that finger touches, which varies over a food
//     product's surface), lets go: the product slips out.
//  4. Balanced again, the gripper lifts: the fingers' remaining friction,
//     after what the in-plane load uses, must carry m (g + a_lift) and the
//     part of the imbalance the belt held.
// Everything is deterministic: what varies from trial to trial is the
// product (its size, edge, mass, surface and the belt under it) and where the
// robot put the gripper, never a chance of success.

#include <array>
#include <string>

#include "pickcell/core/food/grasp_deformation.hpp"

namespace pickcell::sim::food {

using pickcell::food::GraspDeformation;
using pickcell::food::PlanarVector;
using pickcell::food::ProductMechanics;
using pickcell::food::ThreeFingerGripper;

/// What the product and the cell bring to the transition besides the outline.
struct TransitionBody {
  double mass_kg = 0.08;
  double belt_friction = 0.45;  ///< μ_b, product on the (wet) belt
  /// μ where each finger touches (the gripper's μ times the surface's local factor).
  std::array<double, 3> contact_friction{0.8, 0.8, 0.8};
  double finger_length_m = 0.10;  ///< from the bending joint to the tip
  double damping_ratio = 0.6;     ///< ζ of the product held in the grasp
  double lift_accel_m_per_s2 = 15.0;
};

enum class TransitionEnd {
  kHeld,          ///< balanced again and lifted: the presence sensor sees it
  kNoGrasp,       ///< the static grasp was infeasible
  kSlippedOut,    ///< a contact let go in the transition
  kDroppedOnLift  ///< balanced, but the friction left could not carry it up
};

std::string_view to_string(TransitionEnd end);

struct TransitionResult {
  TransitionEnd end = TransitionEnd::kNoGrasp;
  GraspDeformation grasp;  ///< the static grasp at the executed pose
  Vec2 peak_shift_m = Vec2::Zero();
  double peak_turn_rad = 0.0;
  /// Per contact at the peak: tangential over normal load, against its μ.
  std::array<double, 3> peak_friction_use{0.0, 0.0, 0.0};
  double lift_capacity_n = 0.0;  ///< friction left for the lift
  double lift_load_n = 0.0;      ///< m (g + a_lift)
  /// The contacts' net force at the strike, before the product moved (the
  /// static grasp's imbalance with each tip's force split by its compliance).
  Vec2 strike_force_n = Vec2::Zero();
  int steps = 0;  ///< of the transition's balance
  std::string reason;
  bool presence() const { return end == TransitionEnd::kHeld; }
};

/// Runs the strike, the transition and the lift of one grasp.
TransitionResult simulate_transition(const Polygon2& outline_m, const PlanarVector& grasp,
                                     const ThreeFingerGripper& gripper,
                                     const ProductMechanics& mechanics, const TransitionBody& body);

}  // namespace pickcell::sim::food
