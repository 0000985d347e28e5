#include "pickcell/core/regret.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pickcell {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The 48 rim points of the array in the tool frame, cup by cup.
std::array<Vec2, kCupCount * kRimPointsPerCup> array_rim(const GripperSpec& gripper) {
  std::array<Vec2, kCupCount * kRimPointsPerCup> rim;
  for (std::size_t c = 0; c < kCupCount; ++c) {
    const auto cup_rim = gripper.rim_points_tool(c);
    std::copy(cup_rim.begin(), cup_rim.end(), rim.begin() + c * kRimPointsPerCup);
  }
  return rim;
}

}  // namespace

Regret compute_regret(const GripperSpec& gripper, const Polygon2& edge, const Vec2& offset_pca,
                      const RollingParams& params) {
  Regret regret;
  if (edge.empty()) return regret;
  const auto rim_tool = array_rim(gripper);
  std::array<Vec2, rim_tool.size()> rim;
  for (std::size_t i = 0; i < rim.size(); ++i) rim[i] = rim_tool[i] + offset_pca;

  // One pass over all rim-edge pairs gives both nearest-neighbour sets: each rim
  // point's closest edge point (equation 1) and each edge point's closest rim
  // point (equation 2).
  const std::size_t m = edge.size();
  std::vector<double> edge_nearest_sq(m, kInf);
  std::array<double, rim.size()> rim_nearest_sq;
  for (std::size_t i = 0; i < rim.size(); ++i) {
    const double sx = rim[i].x();
    const double sy = rim[i].y();
    double nearest = kInf;
    for (std::size_t j = 0; j < m; ++j) {
      const double dx = sx - edge[j].x();
      const double dy = sy - edge[j].y();
      const double d2 = dx * dx + dy * dy;
      nearest = std::min(nearest, d2);
      edge_nearest_sq[j] = std::min(edge_nearest_sq[j], d2);
    }
    rim_nearest_sq[i] = nearest;
  }

  // Equation (1).
  double cups_sum = 0.0;
  for (std::size_t i = 0; i < rim.size(); ++i) {
    if (!contains(edge, rim[i])) {
      cups_sum += params.outside_penalty;
      continue;
    }
    const double d = std::sqrt(rim_nearest_sq[i]) - params.margin_m;
    cups_sum += d * d;
  }
  regret.cups = cups_sum / static_cast<double>(rim.size());

  // Equation (2): edge points inside a cup cost nothing.
  double meat_sum = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    if (gripper.cup_containing(edge[j] - offset_pca) >= 0) continue;
    meat_sum += std::sqrt(std::max(0.0, std::sqrt(edge_nearest_sq[j]) - params.margin_m));
  }
  regret.meat = meat_sum / static_cast<double>(m);

  // Equation (3).
  const double meat_sq = regret.meat * regret.meat;
  regret.total = regret.cups + meat_sq * meat_sq;
  return regret;
}

RegretOptimum minimize_regret(const GripperSpec& gripper, const Polygon2& edge,
                              const Vec2& start_pca, const RollingParams& params) {
  RegretOptimum best;
  best.offset_pca = start_pca;
  best.regret = compute_regret(gripper, edge, start_pca, params);
  best.evaluations = 1;

  double step = params.optimizer_step_m;
  while (step >= params.optimizer_tolerance_m && best.evaluations < kMaxRegretEvaluations) {
    bool improved = false;
    for (int axis = 0; axis < 2; ++axis) {
      // Try both directions and take the better one, so that the path depends on
      // the shape of R, not on which direction happens to be tried first.
      Vec2 plus = best.offset_pca;
      Vec2 minus = best.offset_pca;
      plus[axis] += step;
      minus[axis] -= step;
      const Regret r_plus = compute_regret(gripper, edge, plus, params);
      const Regret r_minus = compute_regret(gripper, edge, minus, params);
      best.evaluations += 2;
      const bool go_plus = r_plus.total <= r_minus.total;
      const Regret& r_step = go_plus ? r_plus : r_minus;
      if (r_step.total >= best.regret.total) continue;
      const double direction = go_plus ? 1.0 : -1.0;
      best.offset_pca = go_plus ? plus : minus;
      best.regret = r_step;
      improved = true;
      // Keep walking that way while it keeps lowering R.
      while (best.evaluations < kMaxRegretEvaluations) {
        Vec2 candidate = best.offset_pca;
        candidate[axis] += direction * step;
        const Regret r = compute_regret(gripper, edge, candidate, params);
        ++best.evaluations;
        if (r.total >= best.regret.total) break;
        best.offset_pca = candidate;
        best.regret = r;
      }
    }
    if (!improved) step *= 0.5;
  }
  return best;
}

RegretOptimum place_cups_by_regret(const GripperSpec& gripper, const Polygon2& edge,
                                   const RollingParams& params) {
  Eigen::AlignedBox2d box;
  for (const Vec2& p : edge) box.extend(p);
  const double array_length = 2.0 * gripper.spacing_m + gripper.cup.minor_axis_m;
  const double dx = std::max(0.0, 0.25 * (box.sizes().x() - array_length));
  const double dy = std::max(0.0, 0.25 * (box.sizes().y() - gripper.cup.major_axis_m));
  const Vec2 starts[] = {Vec2::Zero(), Vec2(dx, dy), Vec2(dx, -dy), Vec2(-dx, dy), Vec2(-dx, -dy)};
  RegretOptimum best;
  int evaluations = 0;
  for (const Vec2& start : starts) {
    const RegretOptimum candidate = minimize_regret(gripper, edge, start, params);
    evaluations += candidate.evaluations;
    if (evaluations == candidate.evaluations || candidate.regret.total < best.regret.total) {
      best = candidate;
    }
  }
  best.evaluations = evaluations;
  return best;
}

}  // namespace pickcell
