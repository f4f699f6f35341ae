#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/io/ply.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::io;
using sylva::testing::data;

namespace {
const char* kRellisPly = "rellis3d/frame000104-1581624663_170.ply";
using sylva::testing::error_of;
}  // namespace

TEST(Ply, RealRellisScanKeepsTimeRingAndRange) {
  SYLVA_REQUIRE_DATA(kRellisPly);
  const CloudFile f = read_ply(data(kRellisPly).string());
  const PointCloud& c = f.cloud;
  EXPECT_EQ(f.format, "PLY binary_little_endian");
  ASSERT_EQ(c.size(), 131072u);
  ASSERT_TRUE(c.has_time());
  ASSERT_TRUE(c.has_ring());
  ASSERT_TRUE(c.has_intensity());
  ASSERT_NE(c.extra("range"), nullptr);
  ASSERT_NE(c.extra("reflectivity"), nullptr);
  ASSERT_NE(c.extra("noise"), nullptr);
  // Records 1000 and 131071, decoded by hand with Python's struct '<ffffIHBHI'.
  EXPECT_FLOAT_EQ(float(c.xyz[1000].x()), 1.5003541707992554f);
  EXPECT_FLOAT_EQ(c.intensity[1000], 112.0f);
  EXPECT_NEAR(c.time[1000], 730624e-9, 1e-9);  // t is nanoseconds
  EXPECT_EQ(c.ring[1000], 40);
  EXPECT_EQ(c.extra("reflectivity")->values[1000], 25);
  EXPECT_EQ(c.extra("noise")->values[1000], 706);
  EXPECT_EQ(c.extra("range")->values[1000], 1512);
  EXPECT_NEAR(c.time[131071], 99886336e-9, 1e-9);
  EXPECT_EQ(c.ring[131071], 63);
  // A 10 Hz sweep spans just under 100 ms; 64 rings.
  EXPECT_LT(*std::max_element(c.time.begin(), c.time.end()), 0.1f);
  EXPECT_EQ(*std::max_element(c.ring.begin(), c.ring.end()), 63);
}

TEST(Ply, RellisPlyAgreesWithTheKittiBinOfTheSameScan) {
  SYLVA_REQUIRE_DATA("rellis3d/000104.bin");
  const PointCloud ply = read_ply(data(kRellisPly).string()).cloud;
  const PointCloud bin = read_kitti_bin(data("rellis3d/000104.bin").string()).cloud;
  ASSERT_EQ(ply.size(), bin.size());
  // Same sweep, two files from the dataset: the points coincide (RELLIS vel2os1 aside,
  // both are in the os1 frame).
  std::size_t same = 0;
  for (std::size_t i = 0; i < ply.size(); ++i) same += (ply.xyz[i] - bin.xyz[i]).norm() < 1e-4 ? 1 : 0;
  EXPECT_GT(double(same) / ply.size(), 0.99);
}

TEST(Ply, RoundTripAllFormatsAllFields) {
  PointCloud c;
  c.stamp = 1581624663.170;
  for (int i = 0; i < 50; ++i) {
    c.xyz.emplace_back(0.1 * i, -0.37 * i, 1e-3 * i * i);
    c.intensity.push_back(float(i) * 1.5f);
    c.time.push_back(float(i) * 0.002f);
    c.ring.push_back(static_cast<std::uint16_t>(i % 16));
    c.label.push_back(static_cast<std::uint16_t>(i % 9));
  }
  c.add_extra("range").values.assign(50, 12.25);
  sylva::testing::TempDir dir;
  for (PlyFormat fmt : {PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian}) {
    const std::string path = dir.file("c.ply");
    write_ply(path, c, fmt);
    const PointCloud r = read_ply(path).cloud;
    ASSERT_EQ(r.size(), c.size());
    EXPECT_NEAR(r.stamp, c.stamp, 1e-6);
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_LT((r.xyz[i] - c.xyz[i]).norm(), 1e-6);
      EXPECT_EQ(r.intensity[i], c.intensity[i]);
      EXPECT_EQ(r.time[i], c.time[i]);
      EXPECT_EQ(r.ring[i], c.ring[i]);
      EXPECT_EQ(r.label[i], c.label[i]);
    }
    ASSERT_NE(r.extra("range"), nullptr);
    EXPECT_EQ(r.extra("range")->values[7], 12.25);
  }
}

TEST(Ply, LargeCoordinatesKeepMillimetres) {
  PointCloud c;
  c.xyz = {{684321.123, 5678901.456, 312.789}};
  sylva::testing::TempDir dir;
  write_ply(dir.file("utm.ply"), c);
  EXPECT_LT((read_ply(dir.file("utm.ply")).cloud.xyz[0] - c.xyz[0]).norm(), 1e-6);
}

TEST(Ply, HandWrittenAsciiWithFacesAndBigEndianBinary) {
  // An ascii mesh as other tools write it: faces after vertices, a list property.
  const std::string mesh =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255\n1 0 0 128\n0 1 0.5 0\n3 0 1 2\n";
  const PointCloud m = read_ply_memory(mesh, "mesh.ply").cloud;
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.xyz[2], Eigen::Vector3d(0, 1, 0.5));
  EXPECT_EQ(m.extra("red")->values[1], 128);

  // Faces before vertices (binary big endian): the reader skips the face list.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "element vertex 1\nproperty double x\nproperty double y\nproperty double z\n"
                   "property int label\nend_header\n";
  be += char(2);
  append<std::int32_t>(be, 0, Endian::Big);
  append<std::int32_t>(be, 1, Endian::Big);
  append(be, 1.25, Endian::Big);
  append(be, -2.5, Endian::Big);
  append(be, 3.0, Endian::Big);
  append<std::int32_t>(be, 7, Endian::Big);
  const PointCloud b = read_ply_memory(be, "be.ply").cloud;
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b.xyz[0], Eigen::Vector3d(1.25, -2.5, 3.0));
  EXPECT_EQ(b.label[0], 7);
}

TEST(Ply, CorruptedCopiesOfTheRealFile) {
  SYLVA_REQUIRE_DATA(kRellisPly);
  sylva::testing::TempDir dir;
  const auto src = data(kRellisPly);
  const std::string bytes = sylva::testing::slurp(src);

  // Truncated in the body: the header now lies about the size.
  const std::string cut = sylva::testing::truncated_copy(src, bytes.size() - 5, dir, "cut.ply");
  EXPECT_NE(error_of([&] { read_ply(cut); }).find("but only 3801083 bytes follow the header"), std::string::npos);

  // Truncated inside the header.
  const std::string cut_header = sylva::testing::truncated_copy(src, 60, dir, "cut_header.ply");
  EXPECT_NE(error_of([&] { read_ply(cut_header); }).find("no end_header"), std::string::npos);

  // A header that lies: 10x the vertices.
  std::string lying = bytes;
  lying.replace(lying.find("element vertex 131072"), 21, "element vertex 1310720");
  sylva::testing::spit(dir.file("lying.ply"), lying);
  EXPECT_NE(error_of([&] { read_ply(dir.file("lying.ply")); }).find("header says 1310720 vertices"), std::string::npos);

  // Wrong magic.
  std::string magic = bytes;
  magic[0] = 'P';
  sylva::testing::spit(dir.file("magic.ply"), magic);
  EXPECT_NE(error_of([&] { read_ply(dir.file("magic.ply")); }).find("not a PLY file"), std::string::npos);

  // Unknown property type.
  std::string type = bytes;
  type.replace(type.find("property float x"), 16, "property quad  x");
  sylva::testing::spit(dir.file("type.ply"), type);
  EXPECT_NE(error_of([&] { read_ply(dir.file("type.ply")); }).find("unknown property type 'quad'"), std::string::npos);
}

TEST(Ply, BadAsciiBodies) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_NE(error_of([&] { read_ply_memory(head + "1 2 3\n4 5\n", "a.ply"); }).find("shorter than its header"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_ply_memory(head + "1 2 3\n4 five 6\n", "a.ply"); }).find("got 'five'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_ply_memory("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "a.ply"); })
                .find("lacks x, y or z"),
            std::string::npos);
  // NaN points come through as NaN (the caller filters them).
  const PointCloud n = read_ply_memory(head + "nan 2 3\n4 5 6\n", "a.ply").cloud;
  EXPECT_TRUE(std::isnan(n.xyz[0].x()));
}

// Found by fuzz_ply under UBSan (issue 12): a float ring / label of NaN was cast to uint16
// (undefined); it now reads as 0. Fails in the sanitized make test without the fix.
TEST(Ply, NaNRingAndLabelReadAsZero) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float ring\nproperty float label\nend_header\n1 2 3 nan nan\n4 5 6 7 70000\n";
  const PointCloud c = read_ply_memory(ply, "nan.ply").cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.ring[0], 0);
  EXPECT_EQ(c.label[0], 0);
  EXPECT_EQ(c.ring[1], 7);
  EXPECT_EQ(c.label[1], 65535);  // clamped
}
