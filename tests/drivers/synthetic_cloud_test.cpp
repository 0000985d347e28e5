#include "pickcell/drivers/sim/synthetic_cloud.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/pca_frame.hpp"

namespace pickcell::sim {
namespace {

TEST(SyntheticCloud, SameSeedSameBytesOtherSeedOtherCloud) {
  SyntheticCloudOptions options;
  options.points = 2000;
  options.seed = 42;
  const Points a = generate_synthetic_cloud(options);
  const Points b = generate_synthetic_cloud(options);
  ASSERT_EQ(a.size(), 2000u);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])), 0);
  options.seed = 43;
  const Points c = generate_synthetic_cloud(options);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(a[0])), 0);
}

TEST(SyntheticCloud, BellyIsAbout550By280Millimetres) {
  SyntheticCloudOptions options;
  options.points = 20000;
  const Points cloud = generate_synthetic_cloud(options);
  const PcaFrame frame = compute_pca_frame(cloud);
  const Points local = to_pca_frame(cloud, frame);
  Eigen::AlignedBox3f box;
  for (const auto& p : local) box.extend(p);
  EXPECT_NEAR(box.sizes().x(), 0.55, 0.03);
  EXPECT_NEAR(box.sizes().y(), 0.28, 0.03);
  EXPECT_LT(box.sizes().z(), 0.06);  // folds and ridges, but a thin piece
}

TEST(SyntheticCloud, PointsLieOnThePieceSurfaceInItsPose) {
  SyntheticCloudOptions options;
  options.shape = SyntheticShape::kHoled;
  options.points = 3000;
  options.noise_m = 0.0;
  options.X_cloud_piece =
      Eigen::Translation3d(0.2, 0.1, 0.5) * Eigen::AngleAxisd(1.0, Vec3::UnitZ());
  const SyntheticPiece piece = make_synthetic_piece(options);
  for (const auto& p : generate_synthetic_cloud(options)) {
    const Vec3 local = options.X_cloud_piece.inverse() * p.cast<double>();
    ASSERT_TRUE(piece.inside(local.head<2>()));
    ASSERT_NEAR(local.z(), piece.surface_height(local.x(), local.y()), 1e-5);
  }
}

TEST(SyntheticCloud, CurvedPieceSags) {
  SyntheticCloudOptions options;
  options.shape = SyntheticShape::kCurved;
  const SyntheticPiece piece = make_synthetic_piece(options);
  const double sag = piece.thickness_m - 0.5 * piece.bend_per_m * 0.275 * 0.275;
  EXPECT_NEAR(piece.thickness_m - sag, 0.08, 1e-9);
}

TEST(SyntheticCloud, ShapeNames) {
  for (auto shape : {SyntheticShape::kBelly, SyntheticShape::kLoin, SyntheticShape::kBack,
                     SyntheticShape::kLShape, SyntheticShape::kHoled, SyntheticShape::kCurved}) {
    EXPECT_EQ(synthetic_shape_from_string(to_string(shape)), shape);
  }
  EXPECT_THROW(synthetic_shape_from_string("chicken"), InvalidInput);
}

}  // namespace
}  // namespace pickcell::sim
