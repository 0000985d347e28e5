// The food cell's console routes: GET /cell/food (the latest product through
// the camera, its vectors and grasp, the rate and the stored counts),
// GET /cell/food/frame.png (that product's camera frame with the binary
// overlay, at half its size) and GET /stats/food/size-deviation (failure against the measured
// size deviation, from the food rows).

#include <charconv>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../json_numbers.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/cell/food_trial_source.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

constexpr double kDeg = 180.0 / M_PI;

/// An angle as the vision command gives it: degrees in [0, 360), image x towards y.
double degrees(double rad) {
  const double d = std::fmod(rad * kDeg, 360.0);
  return d < 0.0 ? d + 360.0 : d;
}

std::shared_ptr<const FoodLiveView> food_view(ApiServices& s) {
  auto live = s.cell.food_live();
  if (!live) throw NotFound("this cell is not a food cell");
  return live;
}

json counts_json(const db::FoodCounts& c) {
  return {{"trials", c.trials},
          {"S", c.held},
          {"FL", c.failed},
          {"rejected", c.rejected()},
          {"rejected_size", c.rejected_size},
          {"rejected_infeasible", c.rejected_infeasible},
          {"rejected_risk", c.rejected_risk},
          {"missed", c.missed}};
}

/// The latest frame's document: what the finder saw (image pixels) and the
/// sim's record of the product (its measured vectors and the executed grasp,
/// drawn where the product was captured).
json frame_json(const FoodFrame& f) {
  const sim::food::CameraView& view = f.view;
  const auto px = [&](const Vec2& belt_m) { return sim::food::belt_to_image(view, belt_m); };
  json found = json::array();
  for (const food::FoundProduct& p : f.vision.products) {
    found.push_back({{"centroid_px", xy(p.inertia_px.origin)},
                     {"axis_deg", degrees(p.inertia_px.angle_rad)},
                     {"grasp_px", xy(p.grasp_px.origin)},
                     {"grasp_deg", degrees(p.grasp_px.angle_rad)},
                     {"area_px", p.area_px},
                     {"touches_border", p.touches_border}});
  }
  const sim::food::FoodTrial& r = f.record;
  json current = {{"product", f.product},
                  {"fate", f.fate},
                  {"trial", f.trial ? json(*f.trial) : json()},
                  {"size_deviation", number(r.size_deviation)},
                  {"inertia_px", xy(px(r.inertia_measured.origin))},
                  {"inertia_deg", degrees(r.inertia_measured.angle_rad)},
                  {"grasp_px", xy(px(r.grasp_planned.origin))},
                  {"grasp_deg", degrees(r.grasp_planned.angle_rad)},
                  {"ring_radius_px", f.ring_radius_m * view.px_per_m},
                  {"ring_inner_px", (f.ring_radius_m - f.ring_inner_tol_m) * view.px_per_m},
                  {"ring_outer_px", (f.ring_radius_m + f.ring_outer_tol_m) * view.px_per_m}};
  if (r.fate == sim::food::FoodFate::kPicked) {
    const sim::food::TransitionResult& t = r.transition;
    // The grasp was made downstream; the belt's travel since the capture
    // (the executed grasp less the planned one) brings it back to the frame.
    const Vec2 travel = r.grasp_executed.origin - r.grasp_planned.origin;
    json fingers = json::array();
    for (const food::FingerContact& c : t.grasp.fingers) {
      fingers.push_back({{"point_px", xy(px(c.point - travel))},
                         {"reach_mm", number(c.reach_m * 1e3)},
                         {"d_r_mm", number(c.d_r_m * 1e3)},
                         {"dtheta_c_deg", number(c.dtheta_c_rad * kDeg)},
                         {"touches", c.touches},
                         {"in_ring", c.in_ring},
                         {"in_cone", c.in_cone}});
    }
    current["grasp"] = {{"centre_px", xy(px(r.grasp_executed.origin - travel))},
                        {"angle_deg", degrees(r.grasp_executed.angle_rad)},
                        {"fingers", fingers},
                        {"force_n", xy(t.grasp.force_n)},
                        {"moment_nm", number(t.grasp.moment_nm)},
                        {"risk_index", number(t.grasp.risk_index)},
                        {"feasible", t.grasp.feasible},
                        {"presence", t.presence()},
                        {"end", std::string(sim::food::to_string(t.end))}};
  } else {
    current["grasp"] = nullptr;
  }
  return {{"cols", view.cols},
          {"rows", view.rows},
          {"px_per_m", view.px_per_m},
          {"thresholds",
           f.vision_failed ? json() : json::array({f.vision.bounds.lower, f.vision.bounds.upper})},
          {"products", found},
          {"current", current}};
}

/// The frame in grey at half its size, the pixels the vision kept (its
/// binary image: the frame's own grey or the flattened one within the
/// bounds) tinted.
///
/// Why half, and 8 bits at zlib level 3: the camera's sensor noise makes
/// nearly every pixel a fresh literal for deflate, so the full frame in
/// colour was about 300 KB, 1.5 MB/s at the console's 5 frames/s. Halved by
/// area (each pixel the mean of four, the noise halved) it is about 42 KB
/// and takes about 3 ms (level 9 took a third of a second for a third less;
/// OpenCV's encoder writes no palette PNG, which would have saved the
/// colour's three channels). The console stretches the image over the
/// frame's box and draws the vectors in the frame's own pixels (its SVG's
/// viewBox is cols × rows), so the overlay lines up at any image size.
std::string frame_png(const FoodFrame& f) {
  const cv::Size half((f.grey.cols + 1) / 2, (f.grey.rows + 1) / 2);
  cv::Mat grey, colour;
  cv::resize(f.grey, grey, half, 0.0, 0.0, cv::INTER_AREA);
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  if (!f.vision_failed) {
    cv::Mat binary = f.vision.binary;
    if (binary.empty() || binary.size() != f.grey.size())
      cv::inRange(f.grey, cv::Scalar(f.vision.bounds.lower), cv::Scalar(f.vision.bounds.upper),
                  binary);
    // A half pixel is tinted when at least half the frame's pixels under it are kept.
    cv::Mat mask;
    cv::resize(binary, mask, half, 0.0, 0.0, cv::INTER_AREA);
    cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
    cv::Mat tint(colour.size(), colour.type(), cv::Scalar(60, 200, 60));
    cv::Mat blended;
    cv::addWeighted(colour, 0.45, tint, 0.55, 0.0, blended);
    blended.copyTo(colour, mask);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", colour, png, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw IoError("the frame could not be encoded");
  return std::string(png.begin(), png.end());
}

/// A query number in [low, high], or the fallback when absent; else 400.
double number_param(const RequestContext& c, const std::string& name, double fallback, double low,
                    double high) {
  if (!c.query.count(name)) return fallback;
  const std::string& text = c.query.at(name);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) ||
      value < low || value > high) {
    throw ApiError(http::status::bad_request,
                   name + " must be a number from " + json(low).dump() + " to " + json(high).dump(),
                   "/" + name);
  }
  return value;
}

}  // namespace

void add_food_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add({http::verb::get, base + "/cell/food", Right::kRead,
              [&s](RequestContext& c) {
                const auto live = food_view(s);
                const auto frame = live->latest();
                const db::FoodCounts counts =
                    s.store.with([](db::TrialStore& st) { return st.food_counts(); });
                json out = {{"products_per_min", live->products_per_min()},
                            {"counts", counts_json(counts)},
                            {"frame", frame ? frame_json(*frame) : json()}};
                return json_response(http::status::ok, out, c.request);
              },
              /*slow=*/true});
  router.add({http::verb::get, base + "/cell/food/frame.png", Right::kRead,
              [&s](RequestContext& c) {
                const auto frame = food_view(s)->latest();
                if (!frame) throw NotFound("no product has passed the camera yet");
                Response response = text_response(c.request, frame_png(*frame), "image/png");
                response.set(http::field::cache_control, "no-store");
                return response;
              },
              /*slow=*/true});
  router.add({http::verb::get, base + "/stats/food/size-deviation", Right::kRead,
              [&s](RequestContext& c) {
                db::FoodDeviationQuery q;
                q.bin_width = number_param(c, "bin_width", 0.01, 0.001, 1.0);
                q.max = number_param(c, "max", 0.15, 0.001, 1.0);
                if (q.max / q.bin_width > 200.0 + 1e-9)
                  throw ApiError(http::status::bad_request,
                                 "max / bin_width must be at most 200 bins", "/bin_width");
                q.recipe = c.query_or("recipe", "");
                if (q.recipe.size() > 200)
                  throw ApiError(http::status::bad_request, "recipe must be a recipe's name",
                                 "/recipe");
                const auto bins =
                    s.store.with([&](db::TrialStore& st) { return st.food_size_deviation(q); });
                json rows = json::array();
                for (const db::FoodDeviationBin& b : bins) {
                  rows.push_back(
                      {{"lo", b.lo},
                       {"hi", number(b.hi)},
                       {"trials", b.trials},
                       {"failed", b.failed},
                       {"failure_rate", b.trials > 0 ? json(double(b.failed) / b.trials) : json()},
                       {"rejected", b.rejected}});
                }
                return json_response(http::status::ok,
                                     {{"bin_width", q.bin_width},
                                      {"max", q.max},
                                      {"recipe", q.recipe.empty() ? json() : json(q.recipe)},
                                      {"bins", rows}},
                                     c.request);
              },
              /*slow=*/true});
}

}  // namespace pickcell::server
