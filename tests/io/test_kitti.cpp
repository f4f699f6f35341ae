#include <cstring>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::io;
using sylva::testing::data;

using sylva::testing::error_of;

TEST(KittiBin, RealScanCountAndValues) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000000.bin");
  const CloudFile f = read_kitti_bin(data("kitti00/velodyne/000000.bin").string());
  ASSERT_EQ(f.cloud.size(), 124668u);
  // First and last records, read by hand with Python's struct: '<4f'.
  EXPECT_FLOAT_EQ(float(f.cloud.xyz[0].x()), 52.89794158935547f);
  EXPECT_FLOAT_EQ(float(f.cloud.xyz[0].y()), 0.02298973873257637f);
  EXPECT_FLOAT_EQ(float(f.cloud.xyz[0].z()), 1.9979945421218872f);
  EXPECT_FLOAT_EQ(f.cloud.intensity[0], 0.07999999821186066f);
  EXPECT_FLOAT_EQ(float(f.cloud.xyz.back().x()), 4.0923752784729f);
  EXPECT_FALSE(f.cloud.has_time());
}

TEST(KittiBin, SemanticLabelsHistogram) {
  SYLVA_REQUIRE_DATA("kitti00/labels/000000.label");
  const CloudFile f = read_semantic_kitti(data("kitti00/velodyne/000000.bin").string(),
                                          data("kitti00/labels/000000.label").string());
  ASSERT_EQ(f.cloud.label.size(), 124668u);
  std::map<int, int> h;
  for (auto l : f.cloud.label) ++h[l];
  // Counted independently with Python from the raw uint32 & 0xffff.
  EXPECT_EQ(h[40], 34228);  // road
  EXPECT_EQ(h[70], 27123);  // vegetation
  EXPECT_EQ(h[71], 1192);   // trunk
  EXPECT_EQ(h[0], 2184);
  EXPECT_EQ(h.size(), 17u);
  ASSERT_NE(f.cloud.extra("instance"), nullptr);
}

TEST(KittiBin, LabelFileOfAnotherScanIsAnError) {
  SYLVA_REQUIRE_DATA("kitti00/labels/000001.label");
  EXPECT_EQ(error_of([] {
              read_semantic_kitti(data("kitti00/velodyne/000000.bin").string(),
                                  data("kitti00/labels/000001.label").string());
            }),
            "label file has 124605 labels but the scan has 124668 points (" +
                data("kitti00/labels/000001.label").string() + ")");
}

TEST(KittiBin, CorruptedCopies) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000000.bin");
  sylva::testing::TempDir dir;
  const auto bin = data("kitti00/velodyne/000000.bin");
  const std::string cut = sylva::testing::truncated_copy(bin, 124668 * 16 - 7, dir, "cut.bin");
  EXPECT_NE(error_of([&] { read_kitti_bin(cut); }).find("not a multiple of 16"), std::string::npos);
  const std::string label_cut =
      sylva::testing::truncated_copy(data("kitti00/labels/000000.label"), 1001, dir, "cut.label");
  EXPECT_NE(error_of([&] { read_semantic_kitti_labels(label_cut); }).find("not a multiple of 4"), std::string::npos);
  EXPECT_EQ(error_of([&] { read_kitti_bin(dir.file("missing.bin")); }), "no such file (" + dir.file("missing.bin") + ")");
  // An empty file is a valid empty scan.
  sylva::testing::spit(dir.file("empty.bin"), "");
  EXPECT_EQ(read_kitti_bin(dir.file("empty.bin")).cloud.size(), 0u);
}

TEST(KittiBin, WriteRoundTrip) {
  PointCloud c;
  c.xyz = {{1.5, -2.25, 3.0}, {0, 0, 0}};
  c.intensity = {0.5f, 1.0f};
  sylva::testing::TempDir dir;
  write_kitti_bin(dir.file("a.bin"), c);
  const CloudFile f = read_kitti_bin(dir.file("a.bin"));
  ASSERT_EQ(f.cloud.size(), 2u);
  EXPECT_EQ(f.cloud.xyz[0], c.xyz[0]);
  EXPECT_EQ(f.cloud.intensity[1], 1.0f);
}

TEST(KittiCalib, RealCalibTr) {
  SYLVA_REQUIRE_DATA("kitti00/calib.txt");
  const KittiCalib c = read_kitti_calib(data("kitti00/calib.txt").string());
  ASSERT_TRUE(c.has_tr());
  // First row of Tr as printed in the file.
  EXPECT_DOUBLE_EQ(c.matrices.at("Tr")(0, 0), 4.276802e-04);
  EXPECT_DOUBLE_EQ(c.matrices.at("Tr")(0, 1), -9.999673e-01);
  const SE3 T = c.tr();
  EXPECT_NEAR(T.rotation().determinant(), 1.0, 1e-12);
  // Velodyne x (forward) maps to camera z (forward).
  EXPECT_NEAR((T.rotation() * Eigen::Vector3d::UnitX()).z(), 1.0, 1e-3);
}

TEST(KittiCalib, TruncatedCopyOfRealCalib) {
  SYLVA_REQUIRE_DATA("kitti00/calib.txt");
  sylva::testing::TempDir dir;
  const std::string cut = sylva::testing::truncated_copy(data("kitti00/calib.txt"), 40, dir, "calib.txt");
  EXPECT_NE(error_of([&] { read_kitti_calib(cut); }).find("matrix Tr has"), std::string::npos);
}

TEST(KittiCalib, BadLines) {
  EXPECT_EQ(error_of([] { parse_kitti_calib("P0: 1 2 3\n", "c.txt"); }), "matrix P0 has 3 values, expected 12 (c.txt:1)");
  EXPECT_EQ(error_of([] { parse_kitti_calib("P0 1 2 3 4 5 6 7 8 9 10 11 12\n", "c.txt"); }),
            "expected 'NAME: 12 numbers' (c.txt:1)");
  EXPECT_EQ(error_of([] { parse_kitti_calib("\n", "c.txt"); }), "calib file holds no matrices (c.txt)");
}
