// `pickcell vision`: the food cell's vision on one image file: the products
// found, with their inertia and grasp vectors, as text or JSON. Products cut
// from a touching pair say so (`split`); a region too large for one product
// that could not be cut is listed under `unsplit` with the reason.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"
#include "pickcell/drivers/file/grey_image_file.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

using json = nlohmann::json;

struct VisionOptions {
  std::string image;
  std::string product;
  std::optional<int> lower;
  std::optional<int> upper;
  double px_per_mm = 2.0;
  bool json = false;
};

double degrees(double angle_rad) { return food::wrap_angle(angle_rad) * 180.0 / M_PI; }

json product_json(const food::FoundProduct& p) {
  return {{"centroid_px", {p.inertia_px.origin.x(), p.inertia_px.origin.y()}},
          {"axis_deg", degrees(p.inertia_px.angle_rad)},
          {"area_px", p.area_px},
          {"touches_border", p.touches_border},
          {"grasp_px", {p.grasp_px.origin.x(), p.grasp_px.origin.y()}},
          {"grasp_deg", degrees(p.grasp_px.angle_rad)},
          {"split", p.split}};
}

json unsplit_json(const food::UnsplitRegion& u) {
  return {{"centroid_px", {u.centroid_px.x(), u.centroid_px.y()}},
          {"area_px", u.area_px},
          {"touches_border", u.touches_border},
          {"reason", std::string(food::to_string(u.reason))}};
}

int run_vision(const VisionOptions& o) {
  try {
    food::VisionSettings settings;
    settings.product = food::food_product_from_string(o.product);
    settings.px_per_m = o.px_per_mm * 1e3;
    if (o.lower.has_value() != o.upper.has_value())
      throw InvalidInput("give both --lower and --upper, or neither");
    if (o.lower) settings.bounds = food::GreyBounds{*o.lower, *o.upper};
    food::validate(settings);
    const cv::Mat grey = file::read_grey_image(o.image);
    const food::VisionResult result =
        food::find_products(grey, settings, food::standard_grasp(settings.product));
    if (o.json) {
      json products = json::array();
      for (const auto& p : result.products) products.push_back(product_json(p));
      json unsplit = json::array();
      for (const auto& u : result.unsplit) unsplit.push_back(unsplit_json(u));
      std::cout << json{{"products", products},
                        {"thresholds", {result.bounds.lower, result.bounds.upper}},
                        {"unsplit", unsplit}}
                       .dump(2)
                << "\n";
      return 0;
    }
    std::printf("thresholds  %d..%d\n", result.bounds.lower, result.bounds.upper);
    std::printf("products    %zu\n", result.products.size());
    for (const auto& p : result.products) {
      std::printf(
          "  at (%.1f, %.1f) px  axis %.1f deg  area %.0f px  grasp (%.1f, %.1f) px "
          "at %.1f deg%s%s\n",
          p.inertia_px.origin.x(), p.inertia_px.origin.y(), degrees(p.inertia_px.angle_rad),
          p.area_px, p.grasp_px.origin.x(), p.grasp_px.origin.y(), degrees(p.grasp_px.angle_rad),
          p.touches_border ? "  (cut by the border)" : "", p.split ? "  (split from a pair)" : "");
    }
    for (const auto& u : result.unsplit)
      std::printf("  unsplit region at (%.1f, %.1f) px  area %.0f px: %s\n", u.centroid_px.x(),
                  u.centroid_px.y(), u.area_px, std::string(food::to_string(u.reason)).c_str());
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell vision: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_vision_command(CLI::App& app) {
  auto o = std::make_shared<VisionOptions>();
  CLI::App* vision = app.add_subcommand(
      "vision", "Find food products in a grey image: inertia and grasp vectors (food cell)");
  vision->add_option("--image", o->image, "Grey or colour image file (PNG, PGM, ...)")->required();
  vision->add_option("--product", o->product, "burger, trapezoid, fillet or chicken_breast")
      ->required();
  vision->add_option("--lower", o->lower, "Lower grey bound (0-255; default: from the histogram)")
      ->check(CLI::Range(0, 255));
  vision->add_option("--upper", o->upper, "Upper grey bound (0-255)")->check(CLI::Range(0, 255));
  vision->add_option("--px-per-mm", o->px_per_mm, "Image scale on the belt plane")
      ->check(CLI::Range(0.1, 100.0));
  vision->add_flag("--json", o->json, "Print one JSON object instead of text");
  return [o] { return run_vision(*o); };
}

}  // namespace pickcell::cli
