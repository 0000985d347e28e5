#include "pickcell/drivers/sim/meat/referee.hpp"

#include <cmath>

namespace pickcell::sim {

std::string_view to_string(const std::optional<TrialOutcome>& outcome) {
  return outcome ? pickcell::to_string(*outcome) : std::string_view("none");
}

std::string_view to_string(FmlCause cause) {
  return cause == FmlCause::kBox ? "box" : "piece_below";
}

bool travels_sideways(const Vec3& tool_step_m) {
  // Less than a micrometre a tick is standing still (a pure tilt moves the
  // tool's origin not at all).
  constexpr double kStill_m = 1e-6;
  const double horizontal = tool_step_m.head<2>().norm();
  return horizontal > kStill_m && horizontal > std::abs(tool_step_m.z());
}

void Referee::open_pick() {
  truth_ = GroundTruth{};
  open_ = true;
  in_transfer_ = false;
}

void Referee::record_cup_loss(int cup, double t_s, const std::string& why) {
  record(in_transfer_ ? TrialOutcome::kFM : TrialOutcome::kFL, cup, t_s,
         "cup " + std::to_string(cup) + " lost vacuum " +
             (in_transfer_ ? "during the transfer" : "during the lift") + ": " + why);
}

void Referee::record(TrialOutcome outcome, int cup, double t_s, std::string reason) {
  if (!open_) return;
  // FML overrides an earlier cup failure; otherwise the first failure stands.
  const bool first = !truth_.outcome;
  if (first || outcome == TrialOutcome::kFML) {
    if (!first && truth_.outcome == TrialOutcome::kFML) return;
    truth_.outcome = outcome;
    truth_.cup = cup;
    truth_.t_s = t_s;
    truth_.reason = std::move(reason);
  }
}

void Referee::record_double_lift(FmlCause cause, double t_s, std::string reason) {
  if (!open_ || truth_.outcome == TrialOutcome::kFML) return;
  record(TrialOutcome::kFML, -1, t_s, std::move(reason));
  truth_.fml_cause = cause;
}

}  // namespace pickcell::sim
