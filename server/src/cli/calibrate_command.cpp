// `pickcell calibrate --points FILE.csv`: the food cell's camera-to-belt
// homography from marks measured in the image and on the belt.
//
// The file: a header `u_px,v_px,x_mm,y_mm`, then one mark per line; blank
// lines and lines starting with '#' are skipped.

#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/belt_calibration.hpp"
#include "pickcell/core/text_input.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

using json = nlohmann::json;

constexpr std::uintmax_t kMaxPointsFileBytes = 1u << 20;
constexpr std::size_t kMaxPoints = 10000;

struct CalibrateOptions {
  std::string points;
  bool json = false;
};

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

double number(const std::string& field, const std::string& where) {
  double x = 0.0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, x);
  if (ec != std::errc() || ptr != end || !std::isfinite(x))
    throw InvalidInput(where + ": \"" + printable(field, 40) + "\" is not a number");
  return x;
}

std::vector<food::BeltPointPair> read_points(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(path + ": cannot read the points file");
  if (size > kMaxPointsFileBytes) throw InvalidInput(path + ": the points file is over 1 MB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot read the points file");
  std::vector<food::BeltPointPair> pairs;
  std::string line;
  bool header = false;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = path + ":" + std::to_string(n);
    if (!valid_utf8(line)) throw InvalidInput(where + ": not UTF-8 text");
    const std::string text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    std::vector<std::string> fields;
    std::stringstream split(text);
    for (std::string f; std::getline(split, f, ',');) fields.push_back(trim(f));
    if (!header) {
      if (fields != std::vector<std::string>{"u_px", "v_px", "x_mm", "y_mm"})
        throw InvalidInput(where + ": the header must be u_px,v_px,x_mm,y_mm");
      header = true;
      continue;
    }
    if (fields.size() != 4) throw InvalidInput(where + ": a mark has 4 numbers: u, v, x, y");
    if (pairs.size() == kMaxPoints) throw InvalidInput(where + ": more than 10000 marks");
    pairs.push_back({{number(fields[0], where), number(fields[1], where)},
                     {number(fields[2], where) * 1e-3, number(fields[3], where) * 1e-3}});
  }
  if (!header) throw InvalidInput(path + ": no header u_px,v_px,x_mm,y_mm");
  return pairs;
}

int run_calibrate(const CalibrateOptions& o) {
  try {
    const food::BeltCalibration c = food::calibrate_belt(read_points(o.points));
    if (o.json) {
      json H = json::array();
      for (int r = 0; r < 3; ++r)
        H.push_back({c.H_belt_image(r, 0), c.H_belt_image(r, 1), c.H_belt_image(r, 2)});
      json residuals = json::array();
      for (double e : c.residuals_m) residuals.push_back(e * 1e3);
      std::cout << json{{"H_belt_image", H},
                        {"points", c.residuals_m.size()},
                        {"residuals_mm", residuals},
                        {"rms_mm", c.rms_m * 1e3},
                        {"max_mm", c.max_m * 1e3}}
                       .dump(2)
                << "\n";
      return 0;
    }
    std::printf("image (px) to belt (m), from %zu marks:\n", c.residuals_m.size());
    for (int r = 0; r < 3; ++r)
      std::printf("  [%14.6e %14.6e %14.6e]\n", c.H_belt_image(r, 0), c.H_belt_image(r, 1),
                  c.H_belt_image(r, 2));
    std::printf("residuals (mm):");
    for (double e : c.residuals_m) std::printf(" %.2f", e * 1e3);
    std::printf("\nrms %.2f mm, max %.2f mm\n", c.rms_m * 1e3, c.max_m * 1e3);
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "Camera to belt plane from 4 or more marks (food cell): the homography and "
      "each mark's residual");
  calibrate->add_option("--points", o->points, "CSV file: u_px,v_px,x_mm,y_mm")->required();
  calibrate->add_flag("--json", o->json, "Print one JSON object instead of text");
  return [o] { return run_calibrate(*o); };
}

}  // namespace pickcell::cli
