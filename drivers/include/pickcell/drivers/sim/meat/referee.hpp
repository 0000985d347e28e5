#pragma once
// The referee: the sim's own verdict on each pick, from what the mechanisms
// did, kept apart from the signals the cycle records.

#include <optional>
#include <string>
#include <string_view>

#include "pickcell/core/trial_outcome.hpp"

namespace pickcell::sim {

/// What came along in a double lift (FML: more than one object lifted).
enum class FmlCause { kPieceBelow, kBox };
std::string_view to_string(FmlCause cause);

/// The sim's own verdict on a pick, from the mechanisms above. Kept apart from
/// the signals the cycle records.
struct GroundTruth {
  /// The classes are the classifier's (one enum for both); the name is kept for
  /// code that compares against GroundTruth::Outcome::kS etc.
  using Outcome = TrialOutcome;
  std::optional<TrialOutcome> outcome;  ///< empty while the pick is still going on
  int cup = -1;                         ///< the cup that failed first, when one did
  double t_s = 0.0;                     ///< when
  std::optional<FmlCause> fml_cause;    ///< set with an FML outcome
  std::string reason;  ///< e.g. "cup 2 never sealed: leak 31 mm2 over a 7 mm ridge"
};
/// The class's name, or "none" while undecided.
std::string_view to_string(const std::optional<TrialOutcome>& outcome);

/// Records the first failure of a pick (a double lift outranks a cup failure),
/// or its success, while the pick is open.
class Referee {
 public:
  /// A new pick: the verdict open.
  void open_pick();
  /// No more verdicts for this pick.
  void close_pick() { open_ = false; }
  bool pick_open() const { return open_; }
  bool decided() const { return truth_.outcome.has_value(); }
  const GroundTruth& verdict() const { return truth_; }

  void record(TrialOutcome outcome, int cup, double t_s, std::string reason);
  /// A second object came along (outranks a cup failure).
  void record_double_lift(FmlCause cause, double t_s, std::string reason);

 private:
  GroundTruth truth_;
  bool open_ = false;
};

}  // namespace pickcell::sim
