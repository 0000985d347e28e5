#pragma once
// Trial classification from the signals a real cell has: per-cup vacuum traces,
// phase markers and the payload reading (meat paper, section V):
//   S   every cup held through the place;
//   FL  a cup never reached the hold threshold H1, or lost it (below H1 - h1)
//       between the attach and the end of the lift;
//   FM  a cup lost it during the motion to the belt (the move and the place);
//   FML the payload during the move exceeds the planned piece's expected mass
//       by the recipe's ratio (a double lift outranks a cup failure).

#include <string>

#include "pickcell/core/classify/trace_analytics.hpp"
#include "pickcell/core/cycle/trial_record.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/core/trial_outcome.hpp"

namespace pickcell {

/// The verdict with its reason.
struct Classification {
  TrialOutcome outcome = TrialOutcome::kS;
  int cup = -1;  ///< the cup concerned, when one is
  std::optional<Phase> phase;
  double t_s = 0.0;         ///< when it happened (cell time)
  double value = 0.0;       ///< the level (Pa) or payload (kg) that decided
  double confidence = 1.0;  ///< below 1 where the signal was near a threshold
  std::string reason;
};

/// Classifies a completed trial. Trials that did not complete are kAborted.
Classification classify_trial(const TrialRecord& record, const SignalThresholds& thresholds);

}  // namespace pickcell
