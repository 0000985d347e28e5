// record_pcb_trial: the cell's record of a smart-cup trial runs run_pcb_trial's
// physics and draws, and what the server's classifier makes of the record is
// the outcome the sim decided, trial by trial.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <string>

#include "pcb_configs.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/pcb/chamber_direction.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"

namespace pickcell::sim::pcb {
namespace {

using pickcell::pcb::JumpDirection;
using pickcell::pcb::mean_vacuum_pa;
using pickcell::pcb::SmartCupParams;
using pickcell::pcb::Station;

Recipe smart_cup_recipe(StationKind station, ProductKind product, JumpDirection direction) {
  Recipe r;
  r.name = "test-smart-cup";
  r.tool = Tool::kSmartCup;
  r.station = station;
  r.product = product;
  r.smart_cup =
      pcb_params(station == StationKind::kBelt ? Station::kBelt : Station::kTable, direction);
  return r;
}

double mean(const std::array<float, 4>& pa) { return (pa[0] + pa[1] + pa[2] + pa[3]) / 4.0; }

struct Case {
  StationKind station;
  ProductKind product;
};

class RecordedTrials : public ::testing::TestWithParam<Case> {};

// 200 seeds per station and level, haptic and random in turn (the shipped
// recipes): the record's
// classification is the sim's outcome, with the same attempts and jumps.
TEST_P(RecordedTrials, TheClassifierAgreesWithTheSimTrialByTrial) {
  const Case c = GetParam();
  int outcomes[4] = {0, 0, 0, 0};
  for (std::uint64_t seed = 500; seed < 700; ++seed) {
    // The shipped recipes, as the cell would run them.
    const Recipe recipe = shipped_pcb_recipe(
        std::string("pcb-") + (c.product == ProductKind::kPcbRaw ? "l2" : "l1") + "-" +
        (c.station == StationKind::kBelt ? "belt" : "table") + (seed % 2 ? "-random" : "-haptic"));
    const TrialRecord record = record_pcb_trial(recipe, seed, seed, 100.0);
    SmartCupParams params = recipe.smart_cup;
    const Station station = c.station == StationKind::kBelt ? Station::kBelt : Station::kTable;
    params.station = station;
    const PcbTrial sim =
        run_pcb_trial(params, level_of(c.product), seed, scene_for(station), timing_for(station));
    ASSERT_TRUE(record.smart_cup.has_value());
    ASSERT_EQ(record.end, TrialEnd::kCompleted) << seed;
    const Classification verdict = pickcell::pcb::classify_smart_cup_trial(record, params);
    ASSERT_EQ(verdict.outcome, sim.outcome) << "seed " << seed << ": " << verdict.reason;
    ASSERT_EQ(static_cast<int>(record.smart_cup->attempts.size()), sim.attempts) << seed;
    ASSERT_EQ(record.smart_cup->jumps, sim.jumps) << seed;
    EXPECT_EQ(record.smart_cup->first_attempt_success,
              sim.first_attempt_success && sim.outcome == TrialOutcome::kS)
        << seed;
    for (int i = 0; i < sim.attempts; ++i) {
      const auto& a = record.smart_cup->attempts[i];
      EXPECT_EQ(a.grasp_pa, sim.grasp_pa[i]) << seed;
      EXPECT_EQ(a.attempt, i + 1);
    }
    ++outcomes[static_cast<int>(sim.outcome) % 4];
  }
  // Both successes and failures occur, so the agreement is not vacuous.
  EXPECT_GT(outcomes[static_cast<int>(TrialOutcome::kS) % 4], 0);
  EXPECT_GT(outcomes[static_cast<int>(TrialOutcome::kFL) % 4], 0);
}

INSTANTIATE_TEST_SUITE_P(StationsAndLevels, RecordedTrials,
                         ::testing::Values(Case{StationKind::kTable, ProductKind::kPcbBaseplate},
                                           Case{StationKind::kTable, ProductKind::kPcbRaw},
                                           Case{StationKind::kBelt, ProductKind::kPcbBaseplate},
                                           Case{StationKind::kBelt, ProductKind::kPcbRaw}));

// The two beyond-the-paper recipes (adaptive step, belt tracking) agree too.
TEST(RecordPcbTrial, TheAdaptiveAndTrackingRecipesAgreeWithTheSim) {
  for (const char* name : {"pcb-l2-table-adaptive", "pcb-l2-belt-tracking"}) {
    const Recipe recipe = shipped_pcb_recipe(name);
    int successes = 0;
    for (std::uint64_t seed = 900; seed < 1000; ++seed) {
      const TrialRecord record = record_pcb_trial(recipe, seed, 0);
      const PcbTrial sim =
          run_pcb_trial(recipe.smart_cup, level_of(recipe.product), seed,
                        scene_for(recipe.smart_cup.station), timing_for(recipe.smart_cup.station));
      ASSERT_EQ(pickcell::pcb::classify_smart_cup_trial(record, recipe.smart_cup).outcome,
                sim.outcome)
          << name << " seed " << seed;
      ASSERT_EQ(record.smart_cup->jumps, sim.jumps) << name << " seed " << seed;
      successes += sim.outcome == TrialOutcome::kS;
    }
    EXPECT_GT(successes, 0) << name;
  }
}

TEST(RecordPcbTrial, TheRecordHasThePhasesAttemptsAndTraceOfTheTrial) {
  const Recipe recipe =
      smart_cup_recipe(StationKind::kTable, ProductKind::kPcbRaw, JumpDirection::kHaptic);
  int checked_held = 0, checked_jumps = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const TrialRecord r = record_pcb_trial(recipe, seed, 7, 50.0);
    EXPECT_EQ(r.kind, CellKind::kPcb);
    EXPECT_EQ(r.recipe_name, recipe.name);
    EXPECT_EQ(r.index, 7u);
    EXPECT_DOUBLE_EQ(r.start_s, 50.0);
    EXPECT_GT(r.end_s, r.start_s);
    const auto& cup = *r.smart_cup;
    ASSERT_FALSE(cup.attempts.empty());
    // The outline is the board as captured, the first grasp point inside it.
    ASSERT_GE(cup.board_outline_m.size(), 3u);
    EXPECT_LE(cup.board_outline_m.size(), 64u);
    std::vector<cv::Point2f> poly;
    for (const Vec2& p : cup.board_outline_m) poly.emplace_back(p.x(), p.y());
    EXPECT_GT(cv::pointPolygonTest(poly,
                                   cv::Point2f(static_cast<float>(cup.first_grasp_xy_m.x()),
                                               static_cast<float>(cup.first_grasp_xy_m.y())),
                                   false),
              0.0);
    EXPECT_EQ(cup.attempts.front().cup_xy_m, cup.first_grasp_xy_m);
    // Phases in time order; capture first; approach, attach and lift per attempt.
    ASSERT_FALSE(r.phases.empty());
    EXPECT_EQ(r.phases.front().phase, Phase::kCapture);
    for (std::size_t i = 1; i < r.phases.size(); ++i)
      EXPECT_GE(r.phases[i].start_s, r.phases[i - 1].end_s - 1e-9);
    int lifts = 0;
    for (const PhaseMarker& m : r.phases) {
      if (m.phase != Phase::kLift) continue;
      EXPECT_EQ(m.attempt, ++lifts);
    }
    EXPECT_EQ(lifts, static_cast<int>(cup.attempts.size()));
    // The trace: in time order, at the sensor's 100 Hz inside each pause.
    ASSERT_FALSE(cup.chambers.empty());
    for (std::size_t i = 1; i < cup.chambers.size(); ++i)
      EXPECT_GT(cup.chambers[i].t_s, cup.chambers[i - 1].t_s);
    for (const auto& a : cup.attempts) {
      EXPECT_EQ(a.cup_xy_at_capture_m, a.cup_xy_m);  // no belt
      const bool last = &a == &cup.attempts.back();
      if (!last) {
        EXPECT_FALSE(a.held);
        // Eq. 1 in the base frame, as the sequencer used it (tool yaw 0).
        const Vec2 v = pickcell::pcb::haptic_direction_tool(a.grasp_pa, 10.0);
        EXPECT_NEAR((a.direction - v).norm(), 0.0, 1e-12);
        ++checked_jumps;
      }
      if (a.held) {
        ++checked_held;
        EXPECT_GT(mean_vacuum_pa(a.lifted_pa), recipe.smart_cup.hold_vacuum_pa);
        EXPECT_EQ(r.phases.back().phase, Phase::kRelease);
      }
    }
  }
  EXPECT_GT(checked_held, 0);
  EXPECT_GT(checked_jumps, 0);
}

TEST(RecordPcbTrial, OnTheBeltTheCupPositionAtCaptureTakesOffTheBeltsTravel) {
  const Recipe recipe =
      smart_cup_recipe(StationKind::kBelt, ProductKind::kPcbBaseplate, JumpDirection::kHaptic);
  const TrialRecord r = record_pcb_trial(recipe, 11, 0);
  const auto& cup = *r.smart_cup;
  ASSERT_FALSE(cup.attempts.empty());
  const auto& a = cup.attempts.front();
  // The robot waited for the board at the workspace's start: the belt moved it
  // along +y since the capture, and the capture-frame point is the grasp point.
  EXPECT_GT(a.cup_xy_m.y() - a.cup_xy_at_capture_m.y(), 0.1);
  EXPECT_DOUBLE_EQ(a.cup_xy_m.x(), a.cup_xy_at_capture_m.x());
  EXPECT_NEAR((a.cup_xy_at_capture_m - cup.first_grasp_xy_m).norm(), 0.0, 1e-3);
}

// A drop on the way shows in the chamber trace of the move, and a success
// keeps the hold level through the move and the place.
TEST(RecordPcbTrial, TheCarryShowsInTheChamberTrace) {
  int drops = 0, holds = 0;
  for (std::uint64_t seed = 1; seed <= 400 && (drops == 0 || holds == 0); ++seed) {
    const Recipe recipe =
        smart_cup_recipe(StationKind::kTable, ProductKind::kPcbRaw, JumpDirection::kHaptic);
    const TrialRecord r = record_pcb_trial(recipe, seed, 0);
    const auto verdict = pickcell::pcb::classify_smart_cup_trial(r, recipe.smart_cup);
    if (verdict.outcome != TrialOutcome::kS && verdict.outcome != TrialOutcome::kFM) continue;
    double move_from = 0, move_to = 0;
    for (const PhaseMarker& m : r.phases) {
      if (m.phase != Phase::kMove) continue;
      move_from = m.start_s;
      move_to = m.end_s;
    }
    double lowest = 1e9;
    int in_move = 0;
    for (const auto& s : r.smart_cup->chambers) {
      if (s.t_s <= move_from || s.t_s > move_to) continue;
      lowest = std::min(lowest, mean(s.vacuum_pa));
      ++in_move;
    }
    EXPECT_GE(in_move, 10);  // sampled at the sensor rate through the move
    if (verdict.outcome == TrialOutcome::kFM) {
      EXPECT_LT(lowest, 200.0) << seed;  // the open cup
      ++drops;
    } else {
      EXPECT_GT(lowest, recipe.smart_cup.hold_vacuum_pa - 10.0) << seed;
      ++holds;
    }
  }
  EXPECT_GT(drops, 0);
  EXPECT_GT(holds, 0);
}

struct Recorder : PcbTrialObserver {
  double stop_after_s = 1e9;
  int chambers = 0, attempts = 0, phases = 0, captures = 0, times = 0;
  double last_t = -1.0;
  bool monotonic = true;
  void on_capture(const pickcell::pcb::SmartCupTrial&) override { ++captures; }
  void on_phase(const PhaseMarker&) override { ++phases; }
  void on_chamber(const pickcell::pcb::ChamberSample&) override { ++chambers; }
  void on_attempt(const pickcell::pcb::SmartCupAttempt&) override { ++attempts; }
  bool on_time(double t_s) override {
    if (t_s < last_t - 1e-9) monotonic = false;
    last_t = t_s;
    ++times;
    return t_s < stop_after_s;
  }
};

TEST(RecordPcbTrial, TheObserverHearsEverythingTheRecordKeeps) {
  const Recipe recipe =
      smart_cup_recipe(StationKind::kTable, ProductKind::kPcbRaw, JumpDirection::kRandom);
  Recorder seen;
  const TrialRecord r = record_pcb_trial(recipe, 3, 0, 10.0, &seen);
  EXPECT_EQ(seen.captures, 1);
  EXPECT_EQ(seen.chambers, static_cast<int>(r.smart_cup->chambers.size()));
  EXPECT_EQ(seen.attempts, static_cast<int>(r.smart_cup->attempts.size()));
  EXPECT_EQ(seen.phases, static_cast<int>(r.phases.size()));
  EXPECT_TRUE(seen.monotonic);
  EXPECT_GE(seen.times, seen.chambers);
  EXPECT_NEAR(seen.last_t, r.end_s, 1e-9);
  // Pacing calls come at least every sensor period while time passes.
  EXPECT_GE(seen.times, static_cast<int>((r.end_s - r.start_s) * 100.0 * 0.9));
}

TEST(RecordPcbTrial, AnObserverCanAbortTheTrial) {
  const Recipe recipe =
      smart_cup_recipe(StationKind::kTable, ProductKind::kPcbRaw, JumpDirection::kHaptic);
  const TrialRecord full = record_pcb_trial(recipe, 5, 0);
  ASSERT_GT(full.duration_s(), 1.0);
  Recorder stopper;
  stopper.stop_after_s = 0.5;
  const TrialRecord r = record_pcb_trial(recipe, 5, 0, 0.0, &stopper);
  EXPECT_EQ(r.end, TrialEnd::kAborted);
  EXPECT_LT(r.end_s, 1.0);
  EXPECT_EQ(pickcell::pcb::classify_smart_cup_trial(r, recipe.smart_cup).outcome,
            TrialOutcome::kAborted);
}

TEST(RecordPcbTrial, OnlyBoardsOnASmartCup) {
  EXPECT_EQ(level_of(ProductKind::kPcbBaseplate), BoardLevel::kBaseplate);
  EXPECT_EQ(level_of(ProductKind::kPcbRaw), BoardLevel::kRaw);
  try {
    level_of(ProductKind::kBelly);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/product");
  }
  Recipe meat;
  EXPECT_THROW(record_pcb_trial(meat, 1, 0), InvalidInput);
  Recipe wrong_product =
      smart_cup_recipe(StationKind::kTable, ProductKind::kLoin, JumpDirection::kHaptic);
  EXPECT_THROW(record_pcb_trial(wrong_product, 1, 0), InvalidInput);
}

// Issue 11 §2: the scenes with a second board are the scene's, not the
// strategy's: the same seeds for haptic and random, about the station's share.
TEST(PcbStackedScenes, TheSecondBoardDependsOnTheSeedLevelAndStationOnly) {
  const PcbSceneConfig table = scene_for(Station::kTable), belt = scene_for(Station::kBelt);
  int on_table = 0, on_belt = 0;
  const int n = 2000;
  const PcbBoard first = generate_board(BoardLevel::kRaw, 1);  // where it lies is not counted
  for (std::uint64_t seed = 0; seed < n; ++seed) {
    const auto a = draw_second_board(first, BoardLevel::kRaw, seed, table);
    const auto b = draw_second_board(first, BoardLevel::kRaw, seed, table);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_EQ(a->on_first.xy_m, b->on_first.xy_m);
      ++on_table;
    }
    on_belt += draw_second_board(first, BoardLevel::kRaw, seed, belt).has_value();
  }
  EXPECT_NEAR(on_table, table.stacked_board_share * n, 25);
  EXPECT_NEAR(on_belt, belt.stacked_board_share * n, 20);
  // Haptic and random trials at a seed see the same scene.
  for (std::uint64_t seed = 1000; seed < 1100; ++seed) {
    const PcbTrial h = run_pcb_trial(pcb_params(Station::kTable, JumpDirection::kHaptic),
                                     BoardLevel::kBaseplate, seed, table);
    const PcbTrial r = run_pcb_trial(pcb_params(Station::kTable, JumpDirection::kRandom),
                                     BoardLevel::kBaseplate, seed, table);
    ASSERT_EQ(h.second_board, r.second_board) << seed;
  }
}

// FML comes only from a second board that came up, and the cell sees it in
// the payload: over 400 seeded Level 1 table scenes, every FML the sim decides
// had a second board and the classifier calls it from the record; stacked
// scenes where the second board slid off or was not touched are not FML, and
// the classifier says so too.
TEST(PcbStackedScenes, TwoBoardsUpIsFMLAndTheClassifierWeighsIt) {
  const Recipe recipe = shipped_pcb_recipe("pcb-l1-table-haptic");
  int fml = 0, stacked_not_fml = 0;
  for (std::uint64_t seed = 1000; seed < 1400; ++seed) {
    const PcbTrial sim = run_pcb_trial(recipe.smart_cup, BoardLevel::kBaseplate, seed,
                                       scene_for(Station::kTable), timing_for(Station::kTable));
    if (!sim.second_board) {
      ASSERT_NE(sim.outcome, TrialOutcome::kFML) << seed;
      continue;
    }
    const TrialRecord record = record_pcb_trial(recipe, seed, seed);
    const Classification verdict =
        pickcell::pcb::classify_smart_cup_trial(record, recipe.smart_cup);
    EXPECT_EQ(verdict.outcome, sim.outcome) << "seed " << seed << ": " << verdict.reason;
    if (sim.outcome == TrialOutcome::kFML) {
      ++fml;
      // The payload that decided weighs more than the one board expected.
      EXPECT_GT(verdict.value, pickcell::pcb::kTwoBoardsRatio * record.expected_mass_kg) << seed;
    } else {
      ++stacked_not_fml;
    }
  }
  EXPECT_GE(fml, 1);
  EXPECT_GE(stacked_not_fml, 5);
}

// The recorded payload is the robot's: about zero with the cup empty, one
// board's mass while a board hangs, and the expected mass is reckoned from
// the segmented area.
TEST(RecordPcbTrial, ThePayloadTraceWeighsWhatHangsFromTheCup) {
  const Recipe recipe = shipped_pcb_recipe("pcb-l1-table-haptic");
  int checked = 0;
  for (std::uint64_t seed = 1000; seed < 1040 && checked < 5; ++seed) {
    const PcbTrial sim = run_pcb_trial(recipe.smart_cup, BoardLevel::kBaseplate, seed,
                                       scene_for(Station::kTable), timing_for(Station::kTable));
    if (sim.outcome != TrialOutcome::kS || sim.second_board) continue;
    const TrialRecord r = record_pcb_trial(recipe, seed, 0);
    const double mass = generate_board(BoardLevel::kBaseplate, seed).mass_kg;
    // A bare baseplate: the areal density is the FR-4's, the area the camera's.
    EXPECT_NEAR(r.expected_mass_kg, mass, 0.05 * mass) << seed;
    ASSERT_GT(r.payload.size(), 10u);
    // Evenly sampled at the sensor rate from the trial's start.
    for (std::size_t k = 1; k < r.payload.size(); ++k)
      ASSERT_NEAR(r.payload[k].t_s - r.payload[k - 1].t_s, 0.01, 1e-9);
    const PhaseMarker* lift = nullptr;
    const PhaseMarker* approach = nullptr;
    for (const PhaseMarker& m : r.phases) {
      if (m.phase == Phase::kLift) lift = &m;
      if (m.phase == Phase::kApproach && !approach) approach = &m;
    }
    ASSERT_NE(lift, nullptr);
    ASSERT_NE(approach, nullptr);
    for (const PayloadSample& p : r.payload) {
      if (p.t_s < approach->end_s) {
        EXPECT_NEAR(p.mass_kg, 0.0, 0.01) << seed;
      }
      if (p.t_s > lift->end_s - 0.1 && p.t_s <= lift->end_s) {
        EXPECT_NEAR(p.mass_kg, mass, 0.01) << seed;
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

}  // namespace
}  // namespace pickcell::sim::pcb
