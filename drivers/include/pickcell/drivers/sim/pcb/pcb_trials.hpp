#pragma once
// The calibration harness: seeded pick trials of the smart cup on simulated
// PCBs, the regrasp sequencer (core) driving the simulated station. It plays
// the cell's part (camera, segmentation, robot moves and timing); the physics
// stays in PcbWorld.

#include <cstdint>
#include <optional>
#include <vector>

#include "pickcell/core/cycle/trial_record.hpp"
#include "pickcell/core/pcb/smart_cup_params.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/core/trial_outcome.hpp"
#include "pickcell/drivers/sim/pcb/pcb_board.hpp"
#include "pickcell/drivers/sim/pcb/pcb_world.hpp"

namespace pickcell::sim::pcb {

/// How long the robot takes for the regrasp's moves.
struct RobotTiming {
  double move_overhead_s = 0.2;         ///< settle and accelerate, every move
  double vertical_speed_m_per_s = 0.1;  ///< approach and lift
  double lateral_speed_m_per_s = 0.1;   ///< a jump
  // The carry after a hold (recorded trials only: the outcome is decided by then).
  double transport_speed_m_per_s = 0.5;  ///< the swing to the bin
  double place_s = 0.3;                  ///< down into the bin
  double release_s = 0.2;                ///< valves off and the board let go
};

/// One trial's result.
struct PcbTrial {
  TrialOutcome outcome = TrialOutcome::kFL;
  int attempts = 0;
  int jumps = 0;  ///< jumps made before the hold (or before giving up)
  bool first_attempt_success = false;
  bool second_board = false;  ///< the scene had a second board lying on the first
  /// Per attempt: where the cup came down on the board (board frame: the
  /// truth, which the cell does not see) and the chamber vacuum it read.
  std::vector<Vec2> cup_on_board_m;
  std::vector<std::array<double, 4>> grasp_pa;
};

/// A batch's counts.
struct PcbTrialStats {
  int trials = 0;
  int successes = 0;
  int first_attempt_successes = 0;
  int dropped = 0;                      ///< FM
  int double_lifts = 0;                 ///< FML: two boards came up
  int stacked_scenes = 0;               ///< scenes with a second board
  std::vector<int> successes_by_jumps;  ///< successful trials by the jump that held
  double success_rate() const { return trials ? double(successes) / trials : 0.0; }
  double first_attempt_rate() const {
    return trials ? double(first_attempt_successes) / trials : 0.0;
  }
  /// Success within `jumps` jumps, as a fraction of all trials (Fig. 9e-f).
  double success_within(int jumps) const;
};

/// The scene a station has: a still table with its wrist camera, or the belt
/// at 94 mm/s with the input-end camera (noisier sensors, a coarser calibration).
PcbSceneConfig scene_for(pickcell::pcb::Station station);
/// The robot a station has: the table's UR-10, or the belt's MZ-04, slower
/// per attempt as every move also follows the belt.
RobotTiming timing_for(pickcell::pcb::Station station);

/// Whether the scene of `seed` has a second board lying partly on the first,
/// and where (scene.stacked_board_share of scenes): drawn from the seed and
/// the level alone, from a stream of its own, so every other scene is as it
/// would be without it. The second board is another board of the level,
/// at a random yaw, its centre out along a random direction from the first's
/// centre by 20-90% of their two extents that way: from mostly on the first
/// to just over its edge.
std::optional<RestingBoard> draw_second_board(const PcbBoard& first, BoardLevel level,
                                              std::uint64_t seed, const PcbSceneConfig& scene);

/// Runs one trial on the board drawn from `seed`.
PcbTrial run_pcb_trial(const pickcell::pcb::SmartCupParams& params, BoardLevel level,
                       std::uint64_t seed, const PcbSceneConfig& scene,
                       const RobotTiming& timing = {});

/// Runs `n` trials at seeds seed, seed+1, ...
PcbTrialStats run_pcb_trials(const pickcell::pcb::SmartCupParams& params, BoardLevel level, int n,
                             std::uint64_t seed);
PcbTrialStats run_pcb_trials(const pickcell::pcb::SmartCupParams& params, BoardLevel level, int n,
                             std::uint64_t seed, const PcbSceneConfig& scene,
                             const RobotTiming& timing = {});

/// What a recorded trial reports while it runs (the server's live stream and
/// pacing). Every call comes from the thread running the trial.
class PcbTrialObserver {
 public:
  virtual ~PcbTrialObserver() = default;
  /// The board is segmented: the outline and eq. 3's grasp point are set.
  virtual void on_capture(const pickcell::pcb::SmartCupTrial& /*trial*/) {}
  virtual void on_phase(const PhaseMarker& /*marker*/) {}
  virtual void on_chamber(const pickcell::pcb::ChamberSample& /*sample*/) {}
  virtual void on_attempt(const pickcell::pcb::SmartCupAttempt& /*attempt*/) {}
  /// Sim time has reached `t_s` (cell time): a pacer sleeps here to keep it
  /// in step with wall time. Return false to abort the trial now.
  virtual bool on_time(double /*t_s*/) { return true; }
};

/// The board level a product is (kPcbBaseplate Level 1, kPcbRaw Level 2);
/// throws InvalidInput for a product that is not a board.
BoardLevel level_of(ProductKind product);

/// One trial of a smart-cup recipe as the cell records it: the TrialRecord
/// (kind kPcb, phases, `smart_cup` with every attempt and the chamber trace,
/// the robot's payload at the sensor rate, and the expected mass of one
/// board from the segmented area)
/// of the board drawn from `seed`, on the scene and robot of the recipe's
/// station. Cell time starts at `start_s`. The physics and the draws are
/// run_pcb_trial's, so the outcome for a seed is the same.
TrialRecord record_pcb_trial(const Recipe& recipe, std::uint64_t seed, std::uint64_t index,
                             double start_s = 0.0, PcbTrialObserver* observer = nullptr);

}  // namespace pickcell::sim::pcb
