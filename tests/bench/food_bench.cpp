// The food cell's benchmarks.
// - Vision on one 640 × 480 frame with 5 products: double-bound threshold,
//   regions, moments, inertia and grasp vectors (the issue's target: 1 ms or
//   less; the paper's host took 0.9 s), with the recipe's bounds and from the
//   histogram (which fits the belt's light on the frame at half size and
//   flattens the frame by it first). Reference: the threshold pass alone,
//   the least any such vision must do. The same frame with two of its five
//   products touching (one region, cut at its neck): printed against the
//   frame whose products lie apart.
// - The grasp deformation of one grasp on a measured contour (target: 50 us).
//   Reference: one finger's ray against the contour.
// - 500 food trials as `pickcell sim --recipe burger-belt-one --trials 500
//   --speed max` runs them (target: 10 s): products made, measured, queued,
//   grasped and their transitions. Reference: 500 grasp deformations alone.
// After the table it prints each against its target and its reference.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>

#include "../core/food/food_images.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/food/grasp_deformation.hpp"
#include "pickcell/core/food/product_finder.hpp"
#include "pickcell/drivers/sim/food/food_batch.hpp"
#include "run_times.hpp"

namespace {

using namespace pickcell;
using namespace pickcell::food;

constexpr double kPxPerM = 1500.0;

/// Five burgers on a light table, textured, at seeded poses.
const cv::Mat& frame() {
  static const cv::Mat grey = [] {
    cv::Mat g = test::light_table();
    const Polygon2 burger =
        product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
    const double poses[5][3] = {
        {110, 100, 0.3}, {320, 110, 1.9}, {530, 120, 0.9}, {200, 340, 2.6}, {450, 350, 4.1}};
    for (const auto& p : poses)
      test::fill(g, test::placed(burger, kPxPerM, {p[0], p[1]}, p[2]), 70);
    test::add_noise(g, 8.0, 9);
    return g;
  }();
  return grey;
}

/// The same five burgers, two of them end to end and pressed 3 px together.
const cv::Mat& touching_frame() {
  static const cv::Mat grey = [] {
    cv::Mat g = test::light_table();
    const Polygon2 burger =
        product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
    const double pair = 0.2, apart_px = standard_dims(FoodProduct::kBurger).length_m * kPxPerM - 3;
    const double poses[5][3] = {
        {110, 100, 0.3},
        {320, 110, 1.9},
        {530, 120, 0.9},
        {240, 350, pair},
        {240 + apart_px * std::cos(pair), 350 + apart_px * std::sin(pair), pair}};
    for (const auto& p : poses)
      test::fill(g, test::placed(burger, kPxPerM, {p[0], p[1]}, p[2]), 70);
    test::add_noise(g, 8.0, 9);
    return g;
  }();
  return grey;
}

VisionSettings settings(bool histogram) {
  VisionSettings s;
  s.product = FoodProduct::kBurger;
  s.px_per_m = kPxPerM;
  if (!histogram) s.bounds = GreyBounds{0, 140};
  return s;
}

void run_frame(benchmark::State& state, bool histogram) {
  const VisionSettings s = settings(histogram);
  const ProductGrasp grasp = standard_grasp(FoodProduct::kBurger);
  std::size_t found = 0;
  for (auto _ : state) {
    const VisionResult r = find_products(frame(), s, grasp);
    found = r.products.size();
    benchmark::DoNotOptimize(r.products.data());
  }
  if (found != 5) state.SkipWithError("the frame's five products were not all found");
  state.counters["products"] = static_cast<double>(found);
}

void BM_VisionFrame(benchmark::State& state) { run_frame(state, false); }
void BM_VisionFrame_histogram(benchmark::State& state) { run_frame(state, true); }
BENCHMARK(BM_VisionFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VisionFrame_histogram)->Unit(benchmark::kMicrosecond);

/// Five products of which two touch: the pair's region is cut in two.
void BM_VisionFrame_touching(benchmark::State& state) {
  const VisionSettings s = settings(false);
  const ProductGrasp grasp = standard_grasp(FoodProduct::kBurger);
  std::size_t found = 0, split = 0;
  for (auto _ : state) {
    const VisionResult r = find_products(touching_frame(), s, grasp);
    found = r.products.size();
    benchmark::DoNotOptimize(r.products.data());
  }
  for (const FoundProduct& p : find_products(touching_frame(), s, grasp).products) split += p.split;
  if (found != 5 || split != 2) state.SkipWithError("the touching pair was not cut in two");
  state.counters["products"] = static_cast<double>(found);
  state.counters["split"] = static_cast<double>(split);
}
BENCHMARK(BM_VisionFrame_touching)->Unit(benchmark::kMicrosecond);

/// The reference: the double-bound threshold over the frame, nothing else.
void BM_ThresholdPass(benchmark::State& state) {
  for (auto _ : state) {
    const cv::Mat b = binarize(frame(), {0, 140});
    benchmark::DoNotOptimize(b.data);
  }
}
BENCHMARK(BM_ThresholdPass)->Unit(benchmark::kMicrosecond);

/// The first product of the frame, as vision measured it: its contour in metres.
const FoundProduct& measured() {
  static const FoundProduct p = [] {
    FoundProduct q = find_products(frame(), settings(false), standard_grasp(FoodProduct::kBurger))
                         .products.at(0);
    for (Vec2& v : q.contour_px) v /= kPxPerM;
    q.grasp_px.origin /= kPxPerM;
    return q;
  }();
  return p;
}

void BM_GraspDeformation(benchmark::State& state) {
  const ProductGrasp grasp = standard_grasp(FoodProduct::kBurger);
  const ThreeFingerGripper gripper = standard_gripper(grasp);
  const ProductMechanics mechanics = standard_mechanics(FoodProduct::kBurger);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        simulate_grasp(measured().contour_px, measured().grasp_px, gripper, mechanics).force_n);
  state.counters["contour_points"] = static_cast<double>(measured().contour_px.size());
}
BENCHMARK(BM_GraspDeformation)->Unit(benchmark::kMicrosecond);

/// The reference: one finger's ray against the contour.
void BM_RayExit(benchmark::State& state) {
  const Vec2 u = measured().grasp_px.direction();
  for (auto _ : state)
    benchmark::DoNotOptimize(ray_exit(measured().contour_px, measured().grasp_px.origin, u));
}
BENCHMARK(BM_RayExit)->Unit(benchmark::kMicrosecond);

void BM_FoodTrials500(benchmark::State& state) {
  const Recipe recipe = *food_recipe("burger-belt-one");
  int picked = 0;
  for (auto _ : state) {
    const auto r = pickcell::sim::food::run_food_batch(recipe.food, {500, 1, {}, {}});
    picked = r.picked();
    benchmark::DoNotOptimize(picked);
  }
  state.counters["picked"] = picked;
}
BENCHMARK(BM_FoodTrials500)->Unit(benchmark::kMillisecond);

/// The reference: 500 grasp deformations on the measured contour.
void BM_GraspDeformation500(benchmark::State& state) {
  const ProductGrasp grasp = standard_grasp(FoodProduct::kBurger);
  const ThreeFingerGripper gripper = standard_gripper(grasp);
  const ProductMechanics mechanics = standard_mechanics(FoodProduct::kBurger);
  for (auto _ : state)
    for (int i = 0; i < 500; ++i)
      benchmark::DoNotOptimize(
          simulate_grasp(measured().contour_px, measured().grasp_px, gripper, mechanics).force_n);
}
BENCHMARK(BM_GraspDeformation500)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  pickcell::bench::RunTimes times;
  benchmark::RunSpecifiedBenchmarks(&times);
  const double* ref = times.seconds("BM_ThresholdPass");
  for (const char* name : {"BM_VisionFrame", "BM_VisionFrame_histogram"}) {
    const double* s = times.seconds(name);
    if (!s) continue;
    std::printf("%-26s %8.1f us  = %5.3f of the 1 ms target", name, *s * 1e6, *s / 1e-3);
    if (ref && *ref > 0.0) std::printf(", %5.1f x the threshold pass alone", *s / *ref);
    std::printf("\n");
  }
  const double* apart = times.seconds("BM_VisionFrame");
  if (const double* touching = times.seconds("BM_VisionFrame_touching")) {
    std::printf("%-26s %8.1f us  = %5.3f of the 1 ms target", "BM_VisionFrame_touching",
                *touching * 1e6, *touching / 1e-3);
    if (apart && *apart > 0.0)
      std::printf(", %5.2f x the frame with all five apart", *touching / *apart);
    std::printf("\n");
  }
  const double* deform = times.seconds("BM_GraspDeformation");
  const double* ray = times.seconds("BM_RayExit");
  if (deform) {
    std::printf("%-26s %8.1f us  = %5.3f of the 50 us target", "BM_GraspDeformation", *deform * 1e6,
                *deform / 50e-6);
    if (ray && *ray > 0.0) std::printf(", %5.1f x one finger's ray", *deform / *ray);
    std::printf("\n");
  }
  const double* trials = times.seconds("BM_FoodTrials500");
  const double* deform500 = times.seconds("BM_GraspDeformation500");
  if (trials) {
    std::printf("%-26s %8.1f ms  = %5.3f of the 10 s target", "BM_FoodTrials500", *trials * 1e3,
                *trials / 10.0);
    if (deform500 && *deform500 > 0.0)
      std::printf(", %5.1f x 500 grasp deformations", *trials / *deform500);
    std::printf("\n");
  }
  benchmark::Shutdown();
  return 0;
}

// Appended for the adaptive grasp (issue 12 §7; core/food/adaptive_grasp):
// - one adaptive search on the measured contour, its counter `x_deformation`
//   its time over one grasp deformation measured in the same run (the search
//   simulates some 70-80 grasps);
// - 500 trials of `burger-belt-adaptive` (target: 10 s), its counter
//   `x_fixed` its time over 500 trials of `burger-belt-one` in the same run.
#include <chrono>

#include "pickcell/core/food/adaptive_grasp.hpp"

namespace {

/// Seconds per call of `f`, over `n` calls.
template <class F>
double seconds_each(int n, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
}

void BM_AdaptiveGrasp(benchmark::State& state) {
  const ProductGrasp grasp = standard_grasp(FoodProduct::kBurger);
  const ThreeFingerGripper gripper = standard_gripper(grasp);
  const ProductMechanics mechanics = standard_mechanics(FoodProduct::kBurger);
  const auto& m = measured();
  const double one_deformation = seconds_each(2000, [&] {
    benchmark::DoNotOptimize(simulate_grasp(m.contour_px, m.grasp_px, gripper, mechanics).force_n);
  });
  int evaluations = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t runs = 0;
  for (auto _ : state) {
    const AdaptiveGrasp a = adaptive_grasp(m.contour_px, m.grasp_px, gripper, mechanics);
    evaluations = a.evaluations;
    benchmark::DoNotOptimize(a.imbalance_n);
    ++runs;
  }
  const double each =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / runs;
  state.counters["grasps_simulated"] = evaluations;
  state.counters["x_deformation"] = each / one_deformation;
}
BENCHMARK(BM_AdaptiveGrasp)->Unit(benchmark::kMicrosecond);

void BM_AdaptiveFoodTrials500(benchmark::State& state) {
  const Recipe fixed = *food_recipe("burger-belt-one");
  const Recipe adaptive = *food_recipe("burger-belt-adaptive");
  const double fixed_s = seconds_each(1, [&] {
    benchmark::DoNotOptimize(pickcell::sim::food::run_food_batch(fixed.food, {500, 1, {}, {}}));
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t runs = 0;
  int picked = 0;
  for (auto _ : state) {
    picked = pickcell::sim::food::run_food_batch(adaptive.food, {500, 1, {}, {}}).picked();
    benchmark::DoNotOptimize(picked);
    ++runs;
  }
  const double each =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / runs;
  state.counters["picked"] = picked;
  state.counters["of_10s_target"] = each / 10.0;
  state.counters["x_fixed"] = each / fixed_s;
}
BENCHMARK(BM_AdaptiveFoodTrials500)->Unit(benchmark::kMillisecond);

}  // namespace
