#include "pickcell/drivers/file/cloud_file.hpp"

#include <gmock/gmock.h>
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

  /// Why read_cloud_file refused `name` in the test's folder (its
  /// InvalidInput's text), or "accepted".
  std::string refusal(const std::string& name) const {
    try {
      file::read_cloud_file(dir_ / name);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "accepted";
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
    EXPECT_THAT(refusal("flat.pcd"), testing::HasSubstr("WIDTH and HEIGHT must be at least 1"))
        << sides;
  }
}

TEST_F(CloudFile, AHeaderLineAfterDataIsInvalidInputNotAReadPastThePoints) {
  // fuzz_pcd's find: PCL reads header lines on after DATA, and this FIELDS
  // renamed the fields, so that it copied y and z from past the 14-byte point.
  const std::string header =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n";
  for (const char* after :
       {"\nFIELDS x# .P y z rgb\nSIC", "# a comment\nWIDTH 2\n0 0 0 1\n", "POINTS 1\n0 0 0 1\n"}) {
    std::ofstream(dir_ / "after.pcd", std::ios::trunc) << header << after;
    EXPECT_THAT(refusal("after.pcd"), testing::HasSubstr("a header line after DATA")) << after;
  }
  // The same header with its point after DATA reads as it should.
  std::ofstream(dir_ / "after.pcd", std::ios::trunc) << header << "0.5 0.25 1 7\n";
  const Points points = file::read_cloud_file(dir_ / "after.pcd");
  ASSERT_EQ(points.size(), 1u);
  EXPECT_FLOAT_EQ(points[0].x(), 0.5f);
  EXPECT_FLOAT_EQ(points[0].z(), 1.0f);
}

TEST_F(CloudFile, ALineOfBlanksInTheHeaderIsInvalidInputNotACloudWithoutFields) {
  // fuzz_pcd's find: PCL ends its header at a line of blanks alone, then
  // read the points of a cloud without fields through a null pointer.
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
      "POINTS 1\nDATA ascii\n0 0 0\n";
  for (const char* blank : {" \n", "\r\n", "\t \n"}) {
    std::ofstream(dir_ / "blank.pcd", std::ios::trunc) << blank << header;
    EXPECT_THAT(refusal("blank.pcd"), testing::HasSubstr("a line of blanks only in the header"));
  }
  // An empty line is PCL's to skip, and so the file's.
  std::ofstream(dir_ / "blank.pcd", std::ios::trunc) << "\n" << header;
  EXPECT_EQ(file::read_cloud_file(dir_ / "blank.pcd").size(), 1u);
}

TEST_F(CloudFile, AFieldPclHasNoTypeOrNoValuesForIsInvalidInput) {
  for (const auto& [fields, why] :
       {std::pair{"SIZE 2 4 4\nTYPE F F F\nCOUNT 1 1 1\n", "a TYPE F field is SIZE 4 or 8, not 2"},
        std::pair{"SIZE 4 4 4\nTYPE F F F\nCOUNT 0 1 1\n", "COUNT 0 for field x"}}) {
    std::ofstream(dir_ / "field.pcd", std::ios::trunc)
        << "VERSION 0.7\nFIELDS x y z\n"
        << fields << "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n";
    EXPECT_THAT(refusal("field.pcd"), testing::HasSubstr(why));
  }
}

TEST_F(CloudFile, AHeaderAskingForMoreThanItsBodyIsInvalidInputNotAnAllocation) {
  // fuzz_pcd's find: PCL allocates the cloud from the header first, and a
  // COUNT of 1.7 billion asked for 2.4 GB.
  for (const auto& [sides, why] :
       {std::pair{"COUNT 1 1 1 1666666666\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n",
                  "1 point(s) of 6666666676 bytes, more than 512 MiB"},
        std::pair{"COUNT 1 1 1 1\nWIDTH 1000\nHEIGHT 1\nPOINTS 1000\n",
                  "the ASCII body is shorter than 1000 points of 4 values"}}) {
    std::ofstream(dir_ / "big.pcd", std::ios::trunc)
        << "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\n"
        << sides << "DATA ascii\n1 2 3 4\n";
    EXPECT_THAT(refusal("big.pcd"), testing::HasSubstr(why));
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
