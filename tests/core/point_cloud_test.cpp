#include "pickcell/core/point_cloud.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "pickcell/core/errors.hpp"
#include "test_clouds.hpp"

namespace pickcell {
namespace {

using ::testing::HasSubstr;

std::string error_of(Points points) {
  try {
    sanitize_cloud(points);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "no error";
}

TEST(SanitizeCloud, DropsNonFinitePoints) {
  Points points = test::grid_cloud(0.1, 0.1, 0.01, [](double, double) { return 0.0; });
  const std::size_t valid = points.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  points.emplace_back(nan, 0.f, 0.f);
  points.emplace_back(0.f, inf, 0.f);
  points.emplace_back(0.f, 0.f, -inf);
  const CloudReport report = sanitize_cloud(points);
  EXPECT_EQ(report.points_dropped_nonfinite, 3u);
  EXPECT_EQ(points.size(), valid);
}

TEST(SanitizeCloud, RejectsEmptyNanOnlyAndTooFew) {
  EXPECT_THAT(error_of({}), HasSubstr("0 valid points"));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(error_of(Points(500, Eigen::Vector3f(nan, nan, nan))),
              HasSubstr("0 valid points (of 500)"));
  EXPECT_THAT(error_of(test::grid_cloud(0.01, 0.01, 0.005, [](double, double) { return 0.0; })),
              HasSubstr("at least 50"));
}

TEST(SanitizeCloud, RejectsDegenerateClouds) {
  EXPECT_THAT(error_of(Points(200, Eigen::Vector3f(0.1f, 0.2f, 0.3f))), HasSubstr("one spot"));
  Points line;
  for (int i = 0; i < 200; ++i) line.emplace_back(0.002f * i, 0.001f * i, 0.5f);
  EXPECT_THAT(error_of(line), HasSubstr("one line"));
}

}  // namespace
}  // namespace pickcell
