#include "pickcell/drivers/sim/food/grasp_transition.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/food/inertia_vector.hpp"
#include "pickcell/core/plane_vectors.hpp"
#include "pickcell/drivers/sim/gravity.hpp"

namespace pickcell::sim::food {
namespace {

Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }

/// A wrench row for a unit direction `u` acting at `p` (from the centre of mass).
Eigen::Vector3d row(const Vec2& u, const Vec2& p) { return {u.x(), u.y(), cross(p, u)}; }

/// The displacement of the product point `p` for the product's motion q.
Vec2 moved(const Eigen::Vector3d& q, const Vec2& p) { return Vec2(q.x(), q.y()) + q.z() * perp(p); }

/// Part of a load beyond what a Coulomb limit holds.
double beyond(double load, double limit) {
  const double a = std::abs(load);
  return a <= limit ? 0.0 : load * (1.0 - limit / a);
}

/// Whether a grasp cannot hold the product wherever it moves: a finger that
/// meets no edge, or a fingertip outside the ring (landing on the product,
/// or closed to its stop). The static model's friction cone (a finger's
/// force along its axis, grasp_deformation) is the planner's criterion; in
/// the plant a contact holds as long as its own tangential load, from its
/// compliance, stays within its friction, which the transition checks. A
/// finger that has not met the product yet is the transition's to settle.
bool cannot_hold(const GraspDeformation& g, std::string& why) {
  if (g.infeasible.find("meets no edge") != std::string::npos) {
    why = g.infeasible;
    return true;
  }
  for (int i = 0; i < 3; ++i) {
    if (g.fingers[i].in_ring) continue;
    why = "finger " + std::to_string(i + 1) + " lands outside the grasp ring";
    return true;
  }
  return false;
}

struct ContactLoad {
  double normal_n = 0.0;
  double tangential_n = 0.0;
};

}  // namespace

std::string_view to_string(TransitionEnd end) {
  switch (end) {
    case TransitionEnd::kHeld:
      return "held";
    case TransitionEnd::kNoGrasp:
      return "no_grasp";
    case TransitionEnd::kSlippedOut:
      return "slipped_out";
    case TransitionEnd::kDroppedOnLift:
      return "dropped_on_lift";
  }
  return "unknown";
}

TransitionResult simulate_transition(const Polygon2& outline, const PlanarVector& grasp,
                                     const ThreeFingerGripper& gripper,
                                     const ProductMechanics& mechanics,
                                     const TransitionBody& body) {
  return simulate_transition(outline, grasp, gripper, mechanics, body,
                             pickcell::food::simulate_grasp(outline, grasp, gripper, mechanics));
}

TransitionResult simulate_transition(const Polygon2& outline, const PlanarVector& grasp,
                                     const ThreeFingerGripper& gripper,
                                     const ProductMechanics& mechanics, const TransitionBody& body,
                                     pickcell::food::GraspDeformation grasped) {
  TransitionResult out;
  out.grasp = std::move(grasped);
  out.lift_load_n = body.mass_kg * (kGravity_m_per_s2 + body.lift_accel_m_per_s2);
  std::string why;
  if (cannot_hold(out.grasp, why)) {
    out.end = TransitionEnd::kNoGrasp;
    out.reason = why;
    return out;
  }
  const Vec2 com = pickcell::food::inertia_vector(outline).origin;
  const double k_n = mechanics.contact_stiffness_n_per_m;
  // Across the contact: the product's shear under the tip in series with the
  // finger's bending. A tip pressed into an elastic body resists a sideways
  // shift with 2(1 − ν)/(2 − ν) of its normal stiffness (Mindlin's contact
  // compliance); a moist food is nearly incompressible, ν ≈ 0.5: 2/3.
  const double k_bend =
      gripper.finger_bending_n_per_rad / (body.finger_length_m * body.finger_length_m);
  const double k_shear = k_n * 2.0 / 3.0;
  const double k_t = 1.0 / (1.0 / k_bend + 1.0 / k_shear);
  const double weight_n = body.mass_kg * kGravity_m_per_s2;
  const double belt_n = body.belt_friction * weight_n;
  const double scale_m = std::sqrt(pickcell::food::polygon_area(outline) / M_PI);
  const double belt_nm = belt_n * (2.0 / 3.0) * scale_m;

  // Each contact as the fingers first met it: the point on the product (from
  // the centre of mass), its inward normal, the finger's push direction and
  // its reach. A tip sticks where it first touched; from then on, what it
  // presses on the product is the tip's travel relative to that material
  // point: along the finger, by how far the coupled fingers closed past it
  // (r_k − r_c), less the point's own motion with the product (q). Its
  // normal part indents the product (k_n), its tangential part shears the
  // contact and bends the finger (k_t). So a finger that meets a surface
  // inclined by dθ_c to its axis presses it with a tangential share of only
  // (k_t/k_n) tan dθ_c, not the tan dθ_c of a force along the finger; what
  // the product's shift under the stuck tip adds (or takes away, by its
  // direction) is the imbalance's share.
  struct Contact {
    Vec2 at = Vec2::Zero();
    Vec2 normal = Vec2::Zero();
    Vec2 push = Vec2::Zero();
    double reach_m = 0.0;
  };
  std::array<Contact, 3> contact{};
  for (int i = 0; i < 3; ++i) {
    const auto& f = out.grasp.fingers[i];
    const double a = grasp.angle_rad + i * 2.0 * M_PI / 3.0;
    contact[i] = {f.point - com, f.normal_in, -Vec2(std::cos(a), std::sin(a)), f.reach_m};
  }
  // The tip's displacement relative to its material point, with the fingers
  // closed to r_c and the product moved by q (small: its turn linearised).
  const auto relative = [&](int i, const Eigen::Vector3d& q, double r_c) {
    const Contact& c = contact[i];
    return Vec2((c.reach_m - r_c) * c.push - moved(q, c.at));
  };
  const auto normal_at = [&](int i, const Eigen::Vector3d& q) {
    return Vec2(Eigen::Rotation2Dd(q.z()) * contact[i].normal);
  };
  const auto force = [&](int i, const Eigen::Vector3d& q, double r_c) -> ContactLoad {
    const Vec2 d = relative(i, q, r_c);
    const Vec2 n = normal_at(i, q);
    return {k_n * d.dot(n), k_t * d.dot(perp(n))};
  };
  // The coupled fingers close until their pushes along their own axes take
  // the piston's drive: Σ F_k · push_k = drive, over the fingers in contact.
  const auto closed_radius = [&](const Eigen::Vector3d& q) {
    double r_c = std::min({contact[0].reach_m, contact[1].reach_m, contact[2].reach_m});
    for (int pass = 0; pass < 4; ++pass) {
      double axial = 0.0, slope = 0.0;
      for (int i = 0; i < 3; ++i) {
        const ContactLoad l = force(i, q, r_c);
        if (l.normal_n <= 0.0) continue;
        const Vec2 n = normal_at(i, q);
        const Vec2 f = l.normal_n * n + l.tangential_n * perp(n);
        axial += f.dot(contact[i].push);
        const double pn = contact[i].push.dot(n), pt = contact[i].push.dot(perp(n));
        slope += k_n * pn * pn + k_t * pt * pt;
      }
      if (slope <= 0.0) {
        r_c -= 0.001;
        continue;
      }
      r_c += (axial - gripper.drive_force_n) / slope;
    }
    return r_c;
  };
  // The wrench the contacts put on the product (about its centre of mass).
  const auto wrench = [&](const Eigen::Vector3d& q, double r_c) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const ContactLoad l = force(i, q, r_c);
      if (l.normal_n <= 0.0) continue;
      const Vec2 n = normal_at(i, q);
      const Vec2 f = l.normal_n * n + l.tangential_n * perp(n);
      const Vec2 p = contact[i].at + moved(q, contact[i].at);
      w += Eigen::Vector3d(f.x(), f.y(), cross(p, f));
    }
    return w;
  };
  // The grasp's stiffness against a motion of the product, from the
  // contacts' normal and tangential springs.
  const auto stiffness = [&](const Eigen::Vector3d& q, double r_c) {
    Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) {
      if (force(i, q, r_c).normal_n <= 0.0) continue;
      const Vec2 n = normal_at(i, q);
      const Eigen::Vector3d a = row(n, contact[i].at), b = row(perp(n), contact[i].at);
      K += k_n * a * a.transpose() + k_t * b * b.transpose();
    }
    K.diagonal() += 1e-3 * k_n * Eigen::Vector3d(1.0, 1.0, scale_m * scale_m);
    return K;
  };

  // The transition: the product moves by what the belt's friction cannot
  // hold of the contacts' wrench, and the fingers close on it anew, until it
  // is balanced again (a few Newton steps: the contacts are linear springs).
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  double r_c = closed_radius(q);
  out.strike_force_n = wrench(q, r_c).head<2>();
  for (int step = 0; step < 12; ++step) {
    const Eigen::Vector3d w = wrench(q, r_c);
    const double F = w.head<2>().norm();
    const Vec2 F_moving = F > 0.0 ? Vec2(w.head<2>() * (beyond(F, belt_n) / F)) : Vec2::Zero();
    const Eigen::Vector3d moving(F_moving.x(), F_moving.y(), beyond(w.z(), belt_nm));
    if (moving.head<2>().norm() < 1e-4 && std::abs(moving.z()) < 1e-4 * scale_m) break;
    Eigen::Vector3d dq = stiffness(q, r_c).ldlt().solve(moving);
    // A two-finger grasp leaves a direction nearly free: keep a step short.
    const double cap = 0.002 / std::max(0.002, dq.head<2>().norm());
    dq *= std::min(cap, 0.05 / std::max(0.05, std::abs(dq.z())));
    q += dq;
    r_c = closed_radius(q);
    ++out.steps;
  }
  // Where it came to rest, the grasp as the static model sees it: a tip
  // pushed off the ring or out of its cone on the way lets it slip out.
  {
    const Eigen::Rotation2Dd turn(q.z());
    Polygon2 now;
    now.reserve(outline.size());
    for (const Vec2& p : outline) now.push_back(com + turn * (p - com) + q.head<2>());
    const GraspDeformation g = pickcell::food::simulate_grasp(now, grasp, gripper, mechanics);
    if (cannot_hold(g, why)) {
      out.end = TransitionEnd::kSlippedOut;
      out.reason = "in the transition " + why;
      return out;
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (force(i, q, r_c).normal_n > 0.0) continue;
    out.end = TransitionEnd::kSlippedOut;
    out.reason = "finger " + std::to_string(i + 1) + " never met it again";
    return out;
  }
  // The strike overshoots the way back to balance (a step load on a damped
  // spring-mass) before it settles; the drive holds the fingers' radius.
  const double z = std::clamp(body.damping_ratio, 0.0, 0.99);
  const double overshoot = std::exp(-z * M_PI / std::sqrt(1.0 - z * z));
  const Eigen::Vector3d q_peak = (1.0 + overshoot) * q;
  out.peak_shift_m = q_peak.head<2>();
  out.peak_turn_rad = q_peak.z();
  for (int i = 0; i < 3; ++i) {
    const ContactLoad l = force(i, q_peak, r_c);
    const double mu = body.contact_friction[i];
    out.peak_friction_use[i] = l.normal_n > 0.0 ? std::abs(l.tangential_n) / (mu * l.normal_n)
                                                : std::numeric_limits<double>::infinity();
    if (out.peak_friction_use[i] > 1.0 && out.end != TransitionEnd::kSlippedOut) {
      out.end = TransitionEnd::kSlippedOut;
      out.reason =
          "finger " + std::to_string(i + 1) +
          (l.normal_n > 0.0 ? " slid off in the transition" : " lost contact in the transition");
    }
  }
  if (out.end == TransitionEnd::kSlippedOut) return out;
  // The lift: the belt lets go of what it held, the fingers' friction left
  // after the in-plane load carries the weight and the lift's acceleration.
  for (int i = 0; i < 3; ++i) {
    const ContactLoad l = force(i, q, r_c);
    const double grip = body.contact_friction[i] * std::max(0.0, l.normal_n);
    out.lift_capacity_n += std::sqrt(std::max(0.0, grip * grip - l.tangential_n * l.tangential_n));
  }
  if (out.lift_capacity_n < out.lift_load_n + wrench(q, r_c).head<2>().norm()) {
    out.end = TransitionEnd::kDroppedOnLift;
    out.reason = "the fingers' friction could not carry it up";
    return out;
  }
  out.end = TransitionEnd::kHeld;
  return out;
}

}  // namespace pickcell::sim::food
