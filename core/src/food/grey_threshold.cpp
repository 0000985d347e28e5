#include "pickcell/core/food/grey_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

/// Three passes of a 5-bin box: about a Gaussian of 2.5 grey levels, enough
/// to merge the comb of a textured product's histogram into one mode, not
/// so much that it fills the valley to a belt lit unevenly.
GreyHistogram smoothed(const GreyHistogram& h) {
  GreyHistogram a = h, b{};
  constexpr int kHalf = 2;
  for (int pass = 0; pass < 3; ++pass) {
    for (int i = 0; i < 256; ++i) {
      double sum = 0.0;
      int n = 0;
      for (int j = std::max(0, i - kHalf); j <= std::min(255, i + kHalf); ++j, ++n) sum += a[j];
      b[i] = sum / n;
    }
    a = b;
  }
  return a;
}

/// Local maxima holding at least 1% of the image's pixels within ±8 levels,
/// separated by a valley at most half the lower of the two (else merged).
/// A background mode (`background(level)`, where the border's pixels fall)
/// and a product mode are never merged: under a lamp gradient the product's
/// mode spreads and its valley to the belt's fills in, though the border
/// shows where the belt begins.
template <typename IsBackground>
std::vector<int> modes(const GreyHistogram& h, double total, const IsBackground& background) {
  std::vector<int> peaks;
  for (int i = 0; i < 256; ++i) {
    const double left = i > 0 ? h[i - 1] : -1.0;
    const double right = i < 255 ? h[i + 1] : -1.0;
    if (h[i] <= left || h[i] < right) continue;
    double mass = 0.0;
    for (int j = std::max(0, i - 8); j <= std::min(255, i + 8); ++j) mass += h[j];
    if (mass >= 0.01 * total) peaks.push_back(i);
  }
  std::vector<int> kept;
  for (int p : peaks) {
    if (!kept.empty()) {
      const int q = kept.back();
      const double valley = *std::min_element(h.begin() + q, h.begin() + p + 1);
      if (valley > 0.5 * std::min(h[p], h[q]) && background(p) == background(q)) {
        if (h[p] > h[q]) kept.back() = p;
        continue;
      }
    }
    kept.push_back(p);
  }
  return kept;
}

int valley_between(const GreyHistogram& h, int a, int b) {
  return static_cast<int>(std::min_element(h.begin() + a, h.begin() + b + 1) - h.begin());
}

}  // namespace

void check_grey(const cv::Mat& grey) {
  if (grey.empty() || grey.type() != CV_8UC1)
    throw InvalidInput("the image must be a non-empty 8-bit grey image");
}

cv::Mat binarize(const cv::Mat& grey, GreyBounds bounds) {
  check_grey(grey);
  if (bounds.lower < 0 || bounds.upper > 255 || bounds.lower > bounds.upper)
    throw InvalidInput("the grey bounds must satisfy 0 <= lower <= upper <= 255");
  cv::Mat binary;
  cv::inRange(grey, cv::Scalar(bounds.lower), cv::Scalar(bounds.upper), binary);
  return binary;
}

GreyHistogram grey_histogram(const cv::Mat& grey, bool border_only) {
  check_grey(grey);
  // Four counts per level, summed at the end: a belt's pixels repeat a few
  // levels, and one count per level would make each increment wait for the
  // one before (three times slower over a frame).
  std::array<std::array<std::uint32_t, 256>, 4> n{};
  const int rows = grey.rows, cols = grey.cols;
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    if (!border_only || y == 0 || y == rows - 1) {
      int x = 0;
      for (; x + 4 <= cols; x += 4) {
        ++n[0][row[x]];
        ++n[1][row[x + 1]];
        ++n[2][row[x + 2]];
        ++n[3][row[x + 3]];
      }
      for (; x < cols; ++x) ++n[0][row[x]];
    } else {
      ++n[0][row[0]];
      if (cols > 1) ++n[1][row[cols - 1]];
    }
  }
  GreyHistogram h{};
  for (int i = 0; i < 256; ++i) h[i] = double(n[0][i]) + n[1][i] + n[2][i] + n[3][i];
  return h;
}

std::optional<GreyBounds> bounds_from_histogram(const cv::Mat& grey) {
  const GreyHistogram h = smoothed(grey_histogram(grey));
  const GreyHistogram border = grey_histogram(grey, true);
  const double total = static_cast<double>(grey.total());
  // The background: the run of levels about the border's highest mode
  // where the border's histogram stays above a tenth of that mode (a belt
  // lit unevenly spreads over several modes, joined). Not every level the
  // border falls in: a product the border cuts puts its own levels on the
  // border too, apart from the belt's, and taking those for the belt left
  // the frame with no product mode (so the products whole in it went
  // unmeasured). The product: the highest mode left.
  const GreyHistogram border_smoothed = smoothed(border);
  const int border_mode = static_cast<int>(
      std::max_element(border_smoothed.begin(), border_smoothed.end()) - border_smoothed.begin());
  const double floor = 0.1 * border_smoothed[border_mode];
  int belt_low = border_mode, belt_high = border_mode;
  while (belt_low > 0 && border_smoothed[belt_low - 1] >= floor) --belt_low;
  while (belt_high < 255 && border_smoothed[belt_high + 1] >= floor) ++belt_high;
  const auto background = [&](int level) { return level >= belt_low && level <= belt_high; };
  const std::vector<int> peaks = modes(h, total, background);
  if (peaks.size() < 2) return std::nullopt;
  std::optional<std::size_t> found;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    if (background(peaks[i])) continue;
    if (!found || h[peaks[i]] > h[peaks[*found]]) found = i;
  }
  if (!found) return std::nullopt;
  // Products under a lamp gradient fall in several modes (the ones in more
  // light brighter): the product's band takes in the product modes next to
  // the highest, up to the background's either side.
  std::size_t low = *found, high = *found;
  while (low > 0 && !background(peaks[low - 1])) --low;
  while (high + 1 < peaks.size() && !background(peaks[high + 1])) ++high;
  GreyBounds bounds;
  bounds.lower = low == 0 ? 0 : valley_between(h, peaks[low - 1], peaks[low]);
  bounds.upper = high + 1 == peaks.size() ? 255 : valley_between(h, peaks[high], peaks[high + 1]);
  return bounds;
}

}  // namespace pickcell::food
