#pragma once
// The referee: the sim's own verdict on each pick, from what the mechanisms
// did, kept apart from the signals the cycle records.

#include <string>
#include <string_view>

namespace pickcell::sim {

/// The sim's own verdict on a pick, from the mechanisms above. Kept apart from
/// the signals the cycle records.
struct GroundTruth {
  enum class Outcome { kNone, kS, kFL, kFM, kFML };
  Outcome outcome = Outcome::kNone;
  int cup = -1;        ///< the cup that failed first, when one did
  double t_s = 0.0;    ///< when
  std::string reason;  ///< e.g. "cup 2 never sealed: leak 31 mm2 over a 7 mm ridge"
};
std::string_view to_string(GroundTruth::Outcome outcome);

/// Records the first failure of a pick (a double lift outranks a cup failure),
/// or its success, while the pick is open.
class Referee {
 public:
  /// A new pick: the verdict open.
  void open_pick();
  /// No more verdicts for this pick.
  void close_pick() { open_ = false; }
  bool pick_open() const { return open_; }
  bool decided() const { return truth_.outcome != GroundTruth::Outcome::kNone; }
  const GroundTruth& verdict() const { return truth_; }

  void record(GroundTruth::Outcome outcome, int cup, double t_s, std::string reason);

 private:
  GroundTruth truth_;
  bool open_ = false;
};

}  // namespace pickcell::sim
