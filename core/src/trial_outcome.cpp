#include "pickcell/core/trial_outcome.hpp"

namespace pickcell {

std::string_view to_string(TrialOutcome outcome) {
  switch (outcome) {
    case TrialOutcome::kS:
      return "S";
    case TrialOutcome::kFL:
      return "FL";
    case TrialOutcome::kFM:
      return "FM";
    case TrialOutcome::kFML:
      return "FML";
    case TrialOutcome::kAborted:
      return "aborted";
  }
  return "aborted";
}

}  // namespace pickcell
