// `pickcell deform`: the three-finger grasp's imbalance as a product dimension
// moves off its standard size (the food paper's Figs. 15 and 16).

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/deformation_curve.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

using json = nlohmann::json;

struct DeformOptions {
  std::string product;
  std::string vary;
  double from = -0.10;
  double to = 0.10;
  int steps = 21;
  bool json = false;
};

json finger_json(const food::FingerContact& f) {
  return {{"reach_m", f.reach_m},
          {"d_r_m", f.d_r_m},
          {"dtheta_c_deg", f.dtheta_c_rad * 180.0 / M_PI},
          {"dtheta_f_deg", f.dtheta_f_rad * 180.0 / M_PI},
          {"initial_force_n", f.initial_force_n},
          {"steady_force_n", f.steady_force_n},
          {"in_ring", f.in_ring},
          {"in_cone", f.in_cone}};
}

int run_deform(const DeformOptions& o) {
  try {
    const food::FoodProduct product = food::food_product_from_string(o.product);
    const food::FoodDimension dimension = food::food_dimension_from_name(product, o.vary);
    const auto curve = food::deformation_curve(product, dimension, o.from, o.to, o.steps);
    if (o.json) {
      json points = json::array();
      for (const auto& p : curve) {
        json fingers = json::array();
        for (const auto& f : p.grasp.fingers) fingers.push_back(finger_json(f));
        points.push_back({{"deviation", p.deviation},
                          {"force_n", {p.force_product_n.x(), p.force_product_n.y()}},
                          {"moment_nm", p.grasp.moment_nm},
                          {"closed_radius_m", p.grasp.closed_radius_m},
                          {"feasible", p.grasp.feasible},
                          {"infeasible", p.grasp.infeasible},
                          {"risk_index", p.grasp.risk_index},
                          {"fingers", fingers}});
      }
      std::cout << json{{"product", o.product}, {"vary", o.vary}, {"points", points}}.dump(2)
                << "\n";
      return 0;
    }
    std::printf("%s, %s varied; force in the product frame (x along its inertia vector)\n",
                o.product.c_str(), o.vary.c_str());
    std::printf("%9s %9s %9s %11s %6s  %s\n", "deviation", "Fx N", "Fy N", "M N·mm", "risk",
                "grasp");
    for (const auto& p : curve) {
      std::printf("%+8.1f%% %9.3f %9.3f %11.3f %6.2f  %s\n", p.deviation * 100.0,
                  p.force_product_n.x(), p.force_product_n.y(), p.grasp.moment_nm * 1e3,
                  p.grasp.risk_index, p.grasp.feasible ? "ok" : p.grasp.infeasible.c_str());
    }
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell deform: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_deform_command(CLI::App& app) {
  auto o = std::make_shared<DeformOptions>();
  CLI::App* deform = app.add_subcommand(
      "deform", "Three-finger grasp imbalance against a product's size (food cell, Figs. 15-16)");
  deform->add_option("--product", o->product, "burger, trapezoid, fillet or chicken_breast")
      ->required();
  deform
      ->add_option("--vary", o->vary,
                   "The dimension: major/minor (burger), h/b/b1 (trapezoid), length/width")
      ->required();
  deform->add_option("--from", o->from, "First relative deviation (default -0.10)");
  deform->add_option("--to", o->to, "Last relative deviation (default 0.10)");
  deform->add_option("--steps", o->steps, "Points on the curve (default 21)");
  deform->add_flag("--json", o->json, "Print one JSON object instead of a table");
  return [o] { return run_deform(*o); };
}

}  // namespace pickcell::cli
