#include "pickcell/server/cell/food_trial_source.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "../json_numbers.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/ports/lifecycle.hpp"
#include "pickcell/drivers/sim/sim_pacer.hpp"
#include "sim_drivers_json.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

/// How long a held cell waits between looks at its commands (cell time).
/// The camera's view of the belt: ±16 cm along it, ±22 cm across, at
/// 1.2 px/mm (the paper's camera: 1.5 px/mm), so that the longest product
/// (the 19 cm fillet) captured anywhere the sim places it is in the frame.
constexpr int kCols = 384;
constexpr int kRows = 528;
constexpr double kPxPerM = 1200.0;
/// Earlier products still under the camera are in the frame too.
constexpr int kEarlierInFrame = 2;

FoodVector vector_of(const food::PlanarVector& v) { return {v.origin, v.angle_rad}; }

json vector_json(const food::PlanarVector& v) {
  return {{"origin_m", xy(v.origin)}, {"angle_rad", v.angle_rad}};
}

}  // namespace

void FoodLiveView::publish(std::shared_ptr<const FoodFrame> frame, double products_per_min) {
  std::lock_guard lock(mutex_);
  if (frame) latest_ = std::move(frame);
  products_per_min_ = products_per_min;
}

std::shared_ptr<const FoodFrame> FoodLiveView::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

double FoodLiveView::products_per_min() const {
  std::lock_guard lock(mutex_);
  return products_per_min_;
}

sim::food::CameraView food_camera_view() {
  sim::food::CameraView view;
  view.cols = kCols;
  view.rows = kRows;
  view.px_per_m = kPxPerM;
  view.origin_m = Vec2(-0.5 * kCols / kPxPerM, -0.5 * kRows / kPxPerM);
  return view;
}

food::VisionSettings food_vision_settings(food::FoodProduct product) {
  food::VisionSettings settings;
  settings.product = product;
  settings.px_per_m = kPxPerM;
  return settings;
}

FoodTrialRecord food_trial_record(const sim::food::FoodTrial& t, food::FoodProduct product) {
  FoodTrialRecord f;
  f.product = std::string(food::to_string(product));
  f.product_index = t.index;
  f.capture_t_s = t.capture_t_s;
  f.pick_t_s = t.pick_t_s;
  f.size_deviation = t.size_deviation;
  f.inertia = vector_of(t.inertia_measured);
  f.grasp_planned = vector_of(t.grasp_planned);
  f.grasp_executed = vector_of(t.grasp_executed);
  const sim::food::TransitionResult& r = t.transition;
  f.force_n = r.grasp.force_n;
  f.moment_nm = r.grasp.moment_nm;
  f.risk_index = r.grasp.risk_index;
  f.presence = t.presence();
  f.transition_end = std::string(sim::food::to_string(r.end));
  f.reason = r.reason;
  for (std::size_t k = 0; k < 3; ++k) {
    const food::FingerContact& c = r.grasp.fingers[k];
    f.fingers[k] = {c.reach_m, c.d_r_m, c.dtheta_c_rad};
  }
  return f;
}

sim::food::FoodBatchOptions FoodTrialSource::batch_options(std::uint64_t block) const {
  sim::food::FoodBatchOptions options;
  options.trials = kBlockProducts;
  // Block b's seed: far from the next cell's seed + b, as PCB boards are seed + i.
  options.seed = seed_ + 7919 * block;
  return options;
}

void FoodTrialSource::prepare(const Recipe& recipe) {
  if (recipe.kind() != CellKind::kFood)
    throw InvalidInput(recipe.name + " is no food recipe", "/tool");
  food::validate(recipe.food);
  prepared_ = true;
}

void FoodTrialSource::arm() { reset_controls(); }

const sim::food::FoodTrial& FoodTrialSource::next_product(const Recipe& recipe) {
  // A recipe change starts a fresh stream of that recipe's products.
  if (recipe.name != block_recipe_ || next_ >= run_.trials.size()) {
    if (!run_.trials.empty()) {
      block_base_s_ += run_.trials.back().capture_t_s + 60.0 / recipe.food.supply_per_min;
      ++block_;
    }
    if (recipe.name != block_recipe_) block_base_s_ = std::max(block_base_s_, cell_time_s_);
    block_recipe_ = recipe.name;
    run_ = sim::food::run_food_batch_trials(recipe.food, batch_options(block_));
    next_ = 0;
  }
  return run_.trials[next_++];
}

std::shared_ptr<FoodFrame> FoodTrialSource::capture(const Recipe& recipe,
                                                    const sim::food::FoodTrial& product) {
  // A cell nobody watches renders none: a frame (about 20 ms of CPU) costs
  // as much as some 70 products' sims, and 50 sim-plant cells' first frames
  // came in the plant's busiest second.
  if (std::isinf(frame_period_s_)) return nullptr;
  const auto now = std::chrono::steady_clock::now();
  if (last_frame_ && std::chrono::duration<double>(now - *last_frame_).count() < frame_period_s_)
    return nullptr;
  last_frame_ = now;
  auto frame = std::make_shared<FoodFrame>();
  frame->product = products_;
  frame->fate = std::string(sim::food::to_string(product.fate));
  frame->view = food_camera_view();
  frame->record = product;
  frame->ring_radius_m = recipe.food.gripper.ring_radius_m;
  frame->ring_inner_tol_m = recipe.food.gripper.ring_inner_tol_m;
  frame->ring_outer_tol_m = recipe.food.gripper.ring_outer_tol_m;
  // The camera sees this product where it was captured, and the ones before
  // it still wholly in the frame. One the border cuts is left out: the
  // finder takes every grey mode the border falls in for the belt, and would
  // then find no product mode at all (the camera would wait for the next frame).
  std::vector<sim::food::FoodItem> items;
  const std::size_t at = next_ - 1;
  const auto in_frame = [&](const sim::food::FoodItem& item) {
    for (const Vec2& p : sim::food::belt_outline(item)) {
      const Vec2 px = sim::food::belt_to_image(frame->view, p);
      if (px.x() < 2.0 || px.y() < 2.0 || px.x() > frame->view.cols - 3.0 ||
          px.y() > frame->view.rows - 3.0)
        return false;
    }
    return true;
  };
  for (std::size_t k = at >= kEarlierInFrame ? at - kEarlierInFrame : 0; k < at; ++k) {
    sim::food::FoodItem earlier = run_.trials[k].item;
    earlier.at_m.x() +=
        recipe.food.belt_speed_m_per_s * (product.capture_t_s - run_.trials[k].capture_t_s);
    if (in_frame(earlier)) items.push_back(std::move(earlier));
  }
  items.push_back(product.item);
  frame->grey = sim::food::render_food_image(items, sim::food::Lighting::kLightTable, frame->view,
                                             seed_ ^ (products_ * 0x9e3779b97f4a7c15ULL));
  try {
    frame->vision = food::find_products(frame->grey, food_vision_settings(recipe.food.product),
                                        food::standard_grasp(recipe.food.product));
  } catch (const InvalidInput&) {
    // No product mode in the histogram: the trial keeps no bounds.
    frame->vision_failed = true;
  }
  return frame;
}

CycleSummary FoodTrialSource::run(const Recipe& recipe, int trials, std::uint64_t first_index,
                                  CycleObserver& observer) {
  sim::SimPacer pacer(speed_);
  CycleSummary summary;
  summary.next_index = first_index;
  const auto ended = [&](CycleEnd end) {
    end_held();
    summary.end = end;
    return summary;
  };
  if (session_start_s_ < 0.0) session_start_s_ = cell_time_s_;
  while (summary.trials_run < trials) {
    if (const auto end = wait_while_held(pacer, cell_time_s_)) return ended(*end);

    const sim::food::FoodTrial& product = next_product(recipe);
    const double capture_s = block_base_s_ + product.capture_t_s;
    const bool picked = product.fate == sim::food::FoodFate::kPicked;
    // Products leave the cell in the order they were captured; a pick waits
    // in the queue after its capture (the pipeline's own times).
    const double done_s =
        std::max(cell_time_s_, picked ? block_base_s_ + product.pick_t_s : capture_s);
    std::shared_ptr<FoodFrame> frame = capture(recipe, product);
    const std::uint64_t arrival = products_++;
    json event = {{"product", arrival},
                  {"fate", std::string(sim::food::to_string(product.fate))},
                  {"frame", frame != nullptr},
                  {"size_deviation", product.size_deviation},
                  {"inertia", vector_json(product.inertia_measured)},
                  {"grasp_planned", vector_json(product.grasp_planned)}};
    if (picked) {
      const std::uint64_t index = summary.next_index++;
      if (frame) frame->trial = index;
      observer.on_trial_begin(index, capture_s);
      observer.on_phase(index, {Phase::kCapture, capture_s, capture_s, 1});
      pacer.pace(done_s);
      TrialRecord record;
      record.index = index;
      record.kind = CellKind::kFood;
      record.recipe_name = recipe.name;
      record.start_s = capture_s;
      record.end_s = done_s;
      record.phases.push_back({Phase::kCapture, capture_s, capture_s, 1});
      record.phases.push_back({Phase::kAttach, done_s, done_s, 1});
      record.food = food_trial_record(product, recipe.food.product);
      record.food->product_index = static_cast<int>(arrival);
      if (frame && !frame->vision_failed) {
        record.food->threshold_lower = frame->vision.bounds.lower;
        record.food->threshold_upper = frame->vision.bounds.upper;
      }
      const sim::food::TransitionResult& r = product.transition;
      event["trial"] = index;
      event["force_n"] = xy(r.grasp.force_n);
      event["moment_nm"] = r.grasp.moment_nm;
      event["risk_index"] = r.grasp.risk_index;
      event["presence"] = product.presence();
      event["end"] = std::string(sim::food::to_string(r.end));
      ++picked_;
      ++summary.trials_run;
      cell_time_s_ = done_s;
      observer.on_trial(record);
    } else {
      pacer.pace(done_s);
      cell_time_s_ = done_s;
      db::FoodUnpicked unpicked;
      unpicked.recipe = recipe.name;
      unpicked.product = std::string(food::to_string(recipe.food.product));
      unpicked.product_index = static_cast<int>(arrival);
      unpicked.fate = product.fate == sim::food::FoodFate::kMissed ? db::FoodUnpickedFate::kMissed
                      : product.fate == sim::food::FoodFate::kRejectedRisk
                          ? db::FoodUnpickedFate::kRejectedRisk
                      : product.fate == sim::food::FoodFate::kRejectedInfeasible
                          ? db::FoodUnpickedFate::kRejectedInfeasible
                          : db::FoodUnpickedFate::kRejectedSize;
      unpicked.size_deviation = product.size_deviation;
      if (on_unpicked_) on_unpicked_(std::move(unpicked));
    }
    const double elapsed_s = cell_time_s_ - session_start_s_;
    const double per_min = elapsed_s > 0.0 ? 60.0 * static_cast<double>(picked_) / elapsed_s : 0.0;
    event["products_per_min"] = per_min;
    if (live_) live_->publish(std::move(frame), per_min);  // a null frame keeps the last one
    events_.push({"food", std::move(event)});
    if (const auto end = interrupted()) return ended(*end);
  }
  return ended(CycleEnd::kCompleted);
}

json FoodTrialSource::drivers() const {
  if (!prepared_) return json::array();
  return sim_drivers_json({{"robot", "sim_scara"},
                           {"gripper", "three_finger"},
                           {"camera", "food_camera"},
                           {"conveyor", "conveyor"}});
}

}  // namespace pickcell::server
