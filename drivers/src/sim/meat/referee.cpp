#include "pickcell/drivers/sim/meat/referee.hpp"

namespace pickcell::sim {

std::string_view to_string(GroundTruth::Outcome outcome) {
  switch (outcome) {
    case GroundTruth::Outcome::kNone:
      return "none";
    case GroundTruth::Outcome::kS:
      return "S";
    case GroundTruth::Outcome::kFL:
      return "FL";
    case GroundTruth::Outcome::kFM:
      return "FM";
    case GroundTruth::Outcome::kFML:
      return "FML";
  }
  return "none";
}

void Referee::open_pick() {
  truth_ = GroundTruth{};
  open_ = true;
}

void Referee::record(GroundTruth::Outcome outcome, int cup, double t_s, std::string reason) {
  if (!open_) return;
  // FML overrides an earlier cup failure; otherwise the first failure stands.
  const bool first = truth_.outcome == GroundTruth::Outcome::kNone;
  if (first || outcome == GroundTruth::Outcome::kFML) {
    if (!first && truth_.outcome == GroundTruth::Outcome::kFML) return;
    truth_.outcome = outcome;
    truth_.cup = cup;
    truth_.t_s = t_s;
    truth_.reason = std::move(reason);
  }
}

}  // namespace pickcell::sim
