#pragma once
// The meat paper's trial classes (section V), shared by the classifier and the
// simulator's ground truth: S success; FL vacuum lost during the lift; FM lost
// during the motion to the belt; FML more than one object lifted.

#include <string_view>

namespace pickcell {

enum class TrialOutcome { kS, kFL, kFM, kFML, kAborted };
std::string_view to_string(TrialOutcome outcome);

}  // namespace pickcell
