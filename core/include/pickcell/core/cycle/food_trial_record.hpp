#pragma once
// What a food trial (one product picked by the three-finger gripper) keeps
// for the store and the console: the vectors measured and executed, the
// grasp's imbalance, the risk index and the presence sensor's signal. Plain
// numbers only, so that the trial record, the writer and the store need no
// vision or sim header; the food trial source fills it from the sim's record.

#include <array>
#include <optional>
#include <string>

#include "pickcell/core/geometry.hpp"

namespace pickcell {

/// An origin and a direction on the belt plane (the paper's V_I, V_g).
struct FoodVector {
  Vec2 origin_m = Vec2::Zero();
  double angle_rad = 0.0;
};

/// One finger of the executed grasp (Fig. 14).
struct FoodFingerRecord {
  double reach_m = 0.0;       ///< r_k, from the grasp centre
  double d_r_m = 0.0;         ///< r_k − r0
  double dtheta_c_rad = 0.0;  ///< contact normal against the finger's axis
};

/// The food part of a trial (kind kFood).
struct FoodTrialRecord {
  std::string product;          ///< "burger", "trapezoid", ...
  int product_index = 0;        ///< in the belt's arrival order (this cell's count)
  double capture_t_s = 0.0;     ///< cell time of the camera's capture
  double pick_t_s = 0.0;        ///< cell time the fingers closed
  double size_deviation = 0.0;  ///< measured at the camera, relative
  FoodVector inertia;           ///< V_I^C as measured at the capture
  FoodVector grasp_planned;     ///< V_g^C at the capture (eq. 1)
  FoodVector grasp_executed;    ///< where the robot closed the fingers (at the pick)
  Vec2 force_n = Vec2::Zero();  ///< the grasp's imbalance force
  double moment_nm = 0.0;       ///< its moment about the product's centre of mass
  double risk_index = 0.0;
  bool presence = false;       ///< the gripper's presence sensor after the lift
  std::string transition_end;  ///< "held", "no_grasp", "slipped_out", ...
  std::string reason;          ///< the transition's own words, when it failed
  std::array<FoodFingerRecord, 3> fingers{};
  /// The grey bounds the camera's frame was thresholded with, where one was taken.
  std::optional<int> threshold_lower;
  std::optional<int> threshold_upper;
};

}  // namespace pickcell
