#include "pickcell/drivers/file/cloud_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/sim/meat/synthetic_cloud.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;

class CloudFile : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    sim::SyntheticCloudOptions options;
    options.points = 500;
    points_ = sim::generate_synthetic_cloud(options);
  }

  Points points_;
};

TEST_F(CloudFile, RoundTripsPcdAsciiBinaryAndPly) {
  for (const auto& [name, encoding] : {std::pair{"a.pcd", file::CloudEncoding::kAscii},
                                       std::pair{"b.pcd", file::CloudEncoding::kBinary},
                                       std::pair{"c.ply", file::CloudEncoding::kBinary},
                                       std::pair{"d.PLY", file::CloudEncoding::kAscii}}) {
    const fs::path path = dir_ / name;
    file::write_cloud_file(path, points_, encoding);
    const Points back = file::read_cloud_file(path);
    ASSERT_EQ(back.size(), points_.size()) << name;
    for (std::size_t i = 0; i < back.size(); ++i) {
      ASSERT_LT((back[i] - points_[i]).norm(), 1e-5f) << name << " point " << i;
    }
  }
}

TEST_F(CloudFile, MissingFileIsAnIoError) {
  EXPECT_THROW(file::read_cloud_file(dir_ / "nope.pcd"), IoError);
}

TEST_F(CloudFile, UnsupportedExtensionIsNamed) {
  std::ofstream(dir_ / "cloud.xyz") << "1 2 3\n";
  try {
    file::read_cloud_file(dir_ / "cloud.xyz");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(".xyz"), std::string::npos);
  }
}

TEST_F(CloudFile, GarbageIsInvalidInput) {
  std::ofstream(dir_ / "junk.pcd") << "this is not a point cloud\n\x01\x02\x03";
  EXPECT_THROW(file::read_cloud_file(dir_ / "junk.pcd"), InvalidInput);
  std::ofstream(dir_ / "junk.ply") << "ply\nformat nonsense\n";
  EXPECT_THROW(file::read_cloud_file(dir_ / "junk.ply"), InvalidInput);
}

TEST_F(CloudFile, AZeroWidthOrHeightIsInvalidInputNotPclsBusiness) {
  // fuzz_pcd's find: no POINTS line and HEIGHT 0 sent PCL indexing an empty cloud.
  for (const char* sides : {"WIDTH 3\nHEIGHT 0\n", "WIDTH 0\nHEIGHT 1\n"}) {
    std::ofstream(dir_ / "flat.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                        "COUNT 1 1 1\n"
                                     << sides << "VIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n0 0 0\n"
                                     << "0.1 0 0\n0 0.1 0\n";
    try {
      file::read_cloud_file(dir_ / "flat.pcd");
      FAIL() << sides;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("WIDTH and HEIGHT must be at least 1"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST_F(CloudFile, NanPointsAreKeptForTheSanitiser) {
  std::ofstream(dir_ / "nan.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         "POINTS 2\nDATA ascii\nnan nan nan\n0.1 0.2 0.3\n";
  const Points points = file::read_cloud_file(dir_ / "nan.pcd");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_TRUE(std::isnan(points[0].x()));
  EXPECT_FLOAT_EQ(points[1].z(), 0.3f);
}

}  // namespace
}  // namespace pickcell
