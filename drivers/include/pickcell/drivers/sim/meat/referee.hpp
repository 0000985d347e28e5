#pragma once
// The referee: the sim's own verdict on each pick, from what the mechanisms
// did, kept apart from the signals the cycle records.

#include <optional>
#include <string>
#include <string_view>

#include "pickcell/core/geometry.hpp"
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

/// Whether one tick's travel of the tool carries the piece sideways: more
/// horizontal than vertical. The lift raises the piece along the tool's axis
/// (or tilts it about the middle cup, which does not move); the move to the
/// belt is the first travel that is mostly horizontal.
bool travels_sideways(const Vec3& tool_step_m);

/// Records the first failure of a pick (a double lift outranks a cup failure),
/// or its success, while the pick is open.
///
/// A cup that lets go of the piece fails the lift (FL) until the transfer has
/// begun, and the motion (FM) from then on: the transfer begins with the first
/// sideways travel of the tool while it carries the piece, which is where a
/// cell's lift ends and its move to the belt starts.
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
  /// The tool has started carrying the piece sideways (see travels_sideways).
  void begin_transfer() { in_transfer_ = open_; }
  bool in_transfer() const { return in_transfer_; }
  /// A cup let go of the piece: FL before the transfer began, FM after.
  void record_cup_loss(int cup, double t_s, const std::string& why);
  /// A second object came along (outranks a cup failure).
  void record_double_lift(FmlCause cause, double t_s, std::string reason);

 private:
  GroundTruth truth_;
  bool open_ = false;
  bool in_transfer_ = false;
};

}  // namespace pickcell::sim
