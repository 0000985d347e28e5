#pragma once
// The food cell's trials on the simulated cell: products arrive from seeded
// blocks of `run_food_batch_trials` (the sim's full record of each product),
// one after another in cell time, paced to the runtime's speed. Each product
// is the camera's frame at its capture (rendered, and thresholded by the
// product finder: the bounds go with the trial), at most one frame per
// `frame_period_s` of wall time (rendering a frame costs tens of ms, the
// rest of a product well under one: a cell at --speed max must not wait on
// pictures; the sim's vision measures from the outline, so the trial's
// vectors do not depend on it); a picked product is a trial
// (S when the presence sensor sees it after the lift, else FL), a rejected or
// missed one is counted through `on_unpicked` and is no trial. Hold, stop and
// abort act between products. Real food devices do not exist: the runtime
// refuses a food cell with any.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>

#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/food/product_finder.hpp"
#include "pickcell/db/food_store.hpp"
#include "pickcell/drivers/sim/food/food_batch.hpp"
#include "pickcell/drivers/sim/food/food_image.hpp"
#include "pickcell/server/cell/sim_trial_controls.hpp"
#include "pickcell/server/cell/stream_event.hpp"

namespace pickcell::server {

/// The latest product through the camera, for the console's Run page.
struct FoodFrame {
  std::uint64_t product = 0;  ///< arrival number since the cell started
  std::string fate;           ///< picked, rejected_size, rejected_infeasible, rejected_risk, missed
  std::optional<std::uint64_t> trial;  ///< the trial index, when picked
  cv::Mat grey;                        ///< the camera's frame (CV_8UC1)
  sim::food::CameraView view;
  food::VisionResult vision;  ///< what the finder found in the frame
  bool vision_failed = false;
  sim::food::FoodTrial record;    ///< the sim's record of this product
  double ring_radius_m = 0.0;     ///< r0 of the recipe's gripper
  double ring_inner_tol_m = 0.0;  ///< Δr01
  double ring_outer_tol_m = 0.0;  ///< Δr02
};

/// What the cycle thread hands the console: the latest frame (a pointer
/// swapped under a short lock; the PNG is made by the route, off the cycle
/// thread) and the session's rate.
class FoodLiveView {
 public:
  void publish(std::shared_ptr<const FoodFrame> frame, double products_per_min);
  std::shared_ptr<const FoodFrame> latest() const;
  double products_per_min() const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const FoodFrame> latest_;
  double products_per_min_ = 0.0;
};

/// The camera frame a product is captured in: the belt plane around the
/// capture point, at the scale the finder is set to.
sim::food::CameraView food_camera_view();
/// The finder's settings for a recipe's product at that view's scale.
food::VisionSettings food_vision_settings(food::FoodProduct product);

/// The sim record of a product as the trial record keeps it.
FoodTrialRecord food_trial_record(const sim::food::FoodTrial& trial, food::FoodProduct product);

class FoodTrialSource final : public SimTrialControls {
 public:
  /// Products of block b are the seeded batch `batch_options(b)`.
  static constexpr int kBlockProducts = 200;

  /// The console's refresh is 0.4 s: five frames a second are plenty.
  static constexpr double kFramePeriod_s = 0.2;

  using Unpicked = std::function<void(db::FoodUnpicked)>;
  /// `frame_period_s`: the least wall time between two rendered frames (0:
  /// every product; infinity: none, for a cell nobody watches).
  FoodTrialSource(std::uint64_t seed, double speed, BoundedQueue<StreamEvent>& events,
                  std::shared_ptr<FoodLiveView> live, Unpicked on_unpicked,
                  double frame_period_s = kFramePeriod_s)
      : seed_(seed),
        speed_(speed),
        frame_period_s_(frame_period_s),
        events_(events),
        live_(std::move(live)),
        on_unpicked_(std::move(on_unpicked)) {}

  /// The seeded batch behind products kBlockProducts·b .. kBlockProducts·(b+1) − 1.
  sim::food::FoodBatchOptions batch_options(std::uint64_t block) const;

  void prepare(const Recipe& recipe) override;
  void arm() override;
  CycleSummary run(const Recipe& recipe, int trials, std::uint64_t first_index,
                   CycleObserver& observer) override;
  nlohmann::json drivers() const override;
  void renew() override {}  // the belt brings products without end

 private:
  /// The next product, drawing a new block when the last is used up.
  const sim::food::FoodTrial& next_product(const Recipe& recipe);
  /// The product's frame, or null when the last one was rendered too recently.
  std::shared_ptr<FoodFrame> capture(const Recipe& recipe, const sim::food::FoodTrial& product);

  std::uint64_t seed_;
  double speed_;
  double frame_period_s_;
  /// When the last frame was rendered (wall time); none yet at first.
  std::optional<std::chrono::steady_clock::time_point> last_frame_;
  BoundedQueue<StreamEvent>& events_;
  std::shared_ptr<FoodLiveView> live_;
  Unpicked on_unpicked_;
  // The product stream: it goes on from cycle to cycle, as the belt does.
  std::string block_recipe_;
  std::uint64_t block_ = 0;
  sim::food::FoodBatchRun run_;
  std::size_t next_ = 0;
  double block_base_s_ = 0.0;  ///< cell time of the block's t = 0
  double cell_time_s_ = 0.0;
  std::uint64_t products_ = 0;  ///< arrived since the cell started
  std::uint64_t picked_ = 0;    ///< this session
  double session_start_s_ = -1.0;
  bool prepared_ = false;
};

}  // namespace pickcell::server
