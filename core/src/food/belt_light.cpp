#include "pickcell/core/food/belt_light.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/grey_threshold.hpp"

namespace pickcell::food {
namespace {

constexpr int kCellPx = 16;
constexpr int kMinCellsASide = 6;
constexpr int kTerms = 6;
/// A cell within this share of the fitted light is bare belt at the end:
/// the belt's weave and the sensor's noise average out over a cell to a
/// tenth of a per cent; products differ from the belt by a quarter or more.
constexpr double kBeltTolerance = 0.04;
/// While the fit settles, the cells kept lie within this many spreads of
/// the median cell (at least kBeltTolerance): the first fit, over every
/// cell, is pulled towards the products.
constexpr double kSpreads = 3.0;
/// ... and at most this far from it: a first fit bent by a dark product on
/// the border must not keep the product.
constexpr double kMaxTolerance = 0.2;
constexpr int kRounds = 6;
constexpr int kRowsPerGain = 4;
/// The terms fitted in each round: a plane first, which cannot bend into a
/// product the border cuts, then the quadratic.
int terms_in_round(int round) { return round == 0 ? 3 : kTerms; }

using Terms = Eigen::Matrix<double, kTerms, 1>;

Terms monomials(double u, double v) {
  Terms m;
  m << 1.0, u, v, u * u, u * v, v * v;
  return m;
}

struct Cell {
  Terms m;
  double grey = 0.0;
};

/// The least-squares light over the cells `keep` marks, of the first
/// `terms` monomials (3: a plane, 6: a quadratic); nothing when
/// the normal equations are singular.
std::optional<Terms> fit(const std::vector<Cell>& cells, const std::vector<char>& keep, int terms) {
  // The normal equations over the kept cells, all six terms (fixed size:
  // a few multiplies a cell), solved on the first `terms`.
  Eigen::Matrix<double, kTerms, kTerms> a = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Terms b = Terms::Zero();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!keep[i]) continue;
    a.noalias() += cells[i].m * cells[i].m.transpose();
    b += cells[i].grey * cells[i].m;
  }
  const Eigen::Index n = terms;
  const Eigen::MatrixXd an = a.topLeftCorner(n, n);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(an);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
  Terms c = Terms::Zero();
  c.head(n) = ldlt.solve(b.head(n));
  if (!c.allFinite()) return std::nullopt;
  return c;
}

double median(std::vector<double> x) {
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

}  // namespace

double belt_grey(const BeltLight& light, double x, double y, int cols, int rows) {
  const Terms m = monomials((x + 0.5) / cols - 0.5, (y + 0.5) / rows - 0.5);
  double g = 0.0;
  for (int k = 0; k < kTerms; ++k) g += light.coeffs[k] * m[k];
  return light.high > 0.0 ? std::clamp(g, light.low, light.high) : g;
}

std::optional<BeltLight> estimate_belt_light(const cv::Mat& grey, const cv::Mat& not_belt) {
  check_grey(grey);
  if (!not_belt.empty() && (not_belt.type() != CV_8UC1 || not_belt.size() != grey.size()))
    throw InvalidInput("the mask of what is not belt must be 8-bit, the frame's size");
  const int nc = grey.cols / kCellPx, nr = grey.rows / kCellPx;
  if (nc < kMinCellsASide || nr < kMinCellsASide) return std::nullopt;
  // A cell with more than 1% of its pixels masked is not belt (a few belt
  // pixels the sensor's noise takes within a product's bounds are not).
  std::vector<char> masked(static_cast<std::size_t>(nc) * nr, 0);
  if (!not_belt.empty()) {
    cv::Mat share;
    cv::resize(not_belt, share, cv::Size(nc, nr), 0.0, 0.0, cv::INTER_AREA);
    for (int j = 0; j < nr; ++j)
      for (int i = 0; i < nc; ++i)
        masked[static_cast<std::size_t>(j) * nc + i] = share.at<std::uint8_t>(j, i) > 2;
  }
  cv::Mat means;
  cv::resize(grey, means, cv::Size(nc, nr), 0.0, 0.0, cv::INTER_AREA);
  std::vector<Cell> cells;
  cells.reserve(static_cast<std::size_t>(nc) * nr);
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nc; ++i)
      cells.push_back({monomials((i + 0.5) / nc - 0.5, (j + 0.5) / nr - 0.5),
                       static_cast<double>(means.at<std::uint8_t>(j, i))});
  const std::size_t min_cells = std::max<std::size_t>(3 * kTerms, cells.size() / 5);
  // The first fit is on every cell the mask leaves; without a mask, on the
  // border's (the frame's edge is belt, but for the few products it cuts):
  // its median is the belt's, however much of the frame's middle the
  // products cover.
  const auto on_border = [&](std::size_t i) {
    const int col = static_cast<int>(i) % nc, row = static_cast<int>(i) / nc;
    return col == 0 || row == 0 || col == nc - 1 || row == nr - 1;
  };
  std::vector<char> keep(cells.size(), 0);
  for (std::size_t i = 0; i < cells.size(); ++i)
    keep[i] = !masked[i] && (!not_belt.empty() || on_border(i));
  std::vector<double> ratio(cells.size());
  std::optional<Terms> c;
  // The fit over the cells kept, the cells within a few spreads of the
  // median cell kept, until the set settles; then the belt's cells by their
  // distance to the light alone.
  for (int round = 0; round <= kRounds; ++round) {
    c = fit(cells, keep, terms_in_round(round));
    if (!c) return std::nullopt;
    std::vector<double> kept;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const double light = c->dot(cells[i].m);
      ratio[i] = light > 1.0 ? cells[i].grey / light - 1.0 : -1.0;
      if (keep[i]) kept.push_back(ratio[i]);
    }
    const double centre = round < kRounds ? median(kept) : 0.0;
    double tolerance = kBeltTolerance;
    if (round < kRounds) {
      for (double& r : kept) r = std::abs(r - centre);
      tolerance = std::clamp(kSpreads * 1.4826 * median(kept), kBeltTolerance, kMaxTolerance);
    }
    std::size_t n = 0;
    bool changed = false;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const char k = !masked[i] && std::abs(ratio[i] - centre) <= tolerance;
      changed = changed || k != keep[i];
      keep[i] = k;
      n += k;
    }
    if (n < min_cells) return std::nullopt;
    // Settled with the quadratic: on to the last round.
    if (!changed && round >= 1 && round < kRounds) round = kRounds - 1;
  }
  c = fit(cells, keep, kTerms);
  if (!c) return std::nullopt;
  BeltLight light;
  for (int k = 0; k < kTerms; ++k) light.coeffs[k] = (*c)[k];
  light.cells = static_cast<int>(cells.size());
  light.belt_cells = static_cast<int>(std::count(keep.begin(), keep.end(), 1));
  // A fit that settled on something else than the belt leaves the border out.
  std::size_t border = 0, border_belt = 0;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (on_border(i) && !masked[i]) ++border, border_belt += keep[i];
  if (2 * border_belt < border) return std::nullopt;
  // Plausible light: positive everywhere and within a factor of four over
  // the frame (its corners, where a fit swings most, included).
  double low = HUGE_VAL, high = 0.0, sum = 0.0;
  const int steps = 16;
  for (int j = 0; j <= steps; ++j)
    for (int i = 0; i <= steps; ++i) {
      const double g = c->dot(monomials(-0.5 + double(i) / steps, -0.5 + double(j) / steps));
      low = std::min(low, g), high = std::max(high, g);
    }
  light.low = HUGE_VAL, light.high = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const double g = c->dot(cells[i].m);
    sum += g;
    if (keep[i]) light.low = std::min(light.low, g), light.high = std::max(light.high, g);
  }
  if (!(low > 1.0) || !(high < 4.0 * low)) return std::nullopt;
  light.level = sum / static_cast<double>(cells.size());
  return light;
}

cv::Mat flatten(const cv::Mat& grey, const BeltLight& light) {
  check_grey(grey);
  if (!(light.level > 0.0 && light.low > 0.0 && light.high >= light.low))
    throw InvalidInput("the belt's light must be positive (one estimate_belt_light gave)");
  cv::Mat out(grey.size(), CV_8UC1);
  const int cols = grey.cols, rows = grey.rows;
  const auto& c = light.coeffs;
  const float du = 1.0f / static_cast<float>(cols);
  const float u0 = 0.5f * du - 0.5f;
  const float level = static_cast<float>(light.level);
  const float low = static_cast<float>(light.low), high = static_cast<float>(light.high);
  // The gain in 12 fractional bits (at most 4 where the light is plausible):
  // the pixels' products then are integers, a few instructions for many
  // pixels at once.
  std::vector<std::uint16_t> gain(static_cast<std::size_t>(cols));
  for (int y = 0; y < rows; ++y) {
    // The light along the row: a quadratic in u, held within what it is
    // over the belt's cells (under a cluster of products it is extrapolated).
    // Once for every kRowsPerGain rows, at their middle: a plausible light
    // changes by a few hundredths of a grey level over them.
    if (y % kRowsPerGain == 0) {
      const double v = (std::min(rows, y + kRowsPerGain) + y) / (2.0 * rows) - 0.5;
      const float a0 = static_cast<float>(c[0] + c[2] * v + c[5] * v * v);
      const float a1 = static_cast<float>(c[1] + c[4] * v);
      const float a2 = static_cast<float>(c[3]);
      for (int x = 0; x < cols; ++x) {
        const float u = u0 + static_cast<float>(x) * du;
        const float belt = std::min(high, std::max(low, a0 + u * (a1 + u * a2)));
        gain[x] = static_cast<std::uint16_t>(std::min(65535.0f, 4096.0f * level / belt + 0.5f));
      }
    }
    const std::uint8_t* in = grey.ptr<std::uint8_t>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      const std::uint32_t f = (std::uint32_t{in[x]} * gain[x] + 2048u) >> 12;
      o[x] = static_cast<std::uint8_t>(std::min<std::uint32_t>(255u, f));
    }
  }
  return out;
}

}  // namespace pickcell::food
