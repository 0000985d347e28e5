#pragma once
// What happens to a product after the three fingers strike it (the food
// paper, "Grasp performance evaluation"): the imbalance force and moment of
// the deformed grasp shift and turn the product in a transition, until it is
// balanced again or slips out of the fingers; then the gripper lifts it, and
// the presence sensor on the gripper says whether it came along.
//
// The model, on the true outline at the executed grasp:
//  1. The strike (simulate_grasp): where each finger meets the outline, its
//     reach and the contact normal a 10 mm rubber pad feels. A finger that
//     meets no edge, or a fingertip outside the grasp ring (landing on the
//     product, or closed to its stop), holds nothing. (The static model's
//     friction cone, a force along the finger's axis, is the planner's
//     criterion; here a contact holds while its own load stays within its
//     friction.)
//  2. The contacts: each tip sticks where it first touched. What it presses
//     on the product is its travel relative to that material point: along
//     the finger by how far the coupled fingers closed past it, less the
//     point's motion with the product. The normal part indents the product
//     (k), the tangential part shears the contact and bends the finger
//     (k_t: Mindlin's 2/3 k for a nearly incompressible food in series with
//     the finger's bending), so a tip meeting a surface inclined by dθ_c
//     shears it by (k_t/k) tan dθ_c of its normal load. The fingers close
//     until their pushes along their axes take the piston's drive.
//  3. The transition: the product moves by what the belt's Coulomb friction
//     (μ_b m g, its torque μ_b m g ρ with ρ the mean arm of a disc of the
//     product's area) cannot hold of the contacts' wrench, the fingers
//     closing on it anew, until it is balanced again (Newton steps on the
//     linear contact springs). Pushed off the ring on the way, it slips out.
//  4. The strike brings the fingers in at full speed, so the way back to
//     balance is a step load on a damped spring-mass: it overshoots by
//     exp(-ζπ/√(1-ζ²)). At the peak, a contact whose normal load falls to
//     zero, or whose tangential load leaves its own friction (the surface
//     friction where that finger touches, which varies over a food
//     product's surface), lets go: the product slips out.
//  5. Balanced again, the gripper lifts: the fingers' remaining friction,
//     after what the in-plane load uses, must carry m (g + a_lift) and the
//     part of the contacts' wrench the belt held.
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
  kNoGrasp,       ///< a finger met no edge or landed off the grasp ring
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
/// The same from `grasped`, what pickcell::food::simulate_grasp gave for this
/// outline, grasp, gripper and mechanics (a caller that has it already).
TransitionResult simulate_transition(const Polygon2& outline_m, const PlanarVector& grasp,
                                     const ThreeFingerGripper& gripper,
                                     const ProductMechanics& mechanics, const TransitionBody& body,
                                     pickcell::food::GraspDeformation grasped);

}  // namespace pickcell::sim::food
