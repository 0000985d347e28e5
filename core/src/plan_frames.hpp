#pragma once
// Private helper shared by the planners: turn a contact result in the PCA frame
// into the plan's grasp and approach frames and cloud-frame cups.

#include "pickcell/core/cup_contact.hpp"
#include "pickcell/core/grasp_plan.hpp"
#include "pickcell/core/pca_frame.hpp"
#include "pickcell/core/recipe.hpp"

namespace pickcell::detail {

/// The start both planners share: what was planned on, and the PCA frame.
inline void begin_plan(GraspPlan& plan, Strategy strategy, const Points& points_cloud) {
  plan.strategy = strategy;
  plan.points_used = points_cloud.size();
  plan.pca = compute_pca_frame(points_cloud);
}

inline void set_grasp_from_contact(GraspPlan& plan, const ContactResult& contact,
                                   const Recipe& recipe) {
  const Pose& X_cloud_pca = plan.pca.X_cloud_pca;
  plan.X_cloud_grasp = X_cloud_pca * Eigen::Translation3d(plan.offset_pca.x(), plan.offset_pca.y(),
                                                          contact.grasp_z_pca_m);
  plan.X_cloud_approach =
      translated_along_local_z(plan.X_cloud_grasp, recipe.contact.approach_height_m);
  plan.cups = contact.cups;
  for (CupContact& cup : plan.cups) {
    cup.center_cloud = X_cloud_pca * cup.center_cloud;
    for (Vec3& r : cup.rim_cloud) r = X_cloud_pca * r;
  }
  plan.warnings.insert(plan.warnings.end(), contact.warnings.begin(), contact.warnings.end());
}

}  // namespace pickcell::detail
