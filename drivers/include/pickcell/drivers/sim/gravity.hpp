#pragma once
// Standard gravity, for the sims' weights and loads.

namespace pickcell::sim {

inline constexpr double kGravity_m_per_s2 = 9.81;

}  // namespace pickcell::sim
