// CDR reading against hand-built byte strings whose layout is worked out by hand
// (XCDR1: alignment counted from the byte after the 4-byte encapsulation header).
#include <cstring>

#include <gtest/gtest.h>

#include "sylva/ros/cdr.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/pointcloud2.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using sylva::testing::error_of;

namespace {

std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int x : b) s.push_back(char(x));
  return s;
}

void put_le_double(std::string& s, double v) {
  char b[8];
  std::memcpy(b, &v, 8);
  s.append(b, 8);
}

}  // namespace

TEST(Cdr, HeaderLittleEndian) {
  // sec=1, nanosec=2, frame_id "ab" (length 3 with the NUL).
  const std::string m = bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0});
  const Header h = decode_header(m, "test");
  EXPECT_EQ(h.stamp.sec, 1);
  EXPECT_EQ(h.stamp.nanosec, 2u);
  EXPECT_EQ(h.frame_id, "ab");
}

TEST(Cdr, HeaderBigEndian) {
  const std::string m = bytes({0, 0, 0, 0, 0, 0, 0, 7, 0, 0, 1, 0, 0, 0, 0, 4, 'i', 'm', 'u', 0});
  const Header h = decode_header(m, "test");
  EXPECT_EQ(h.stamp.sec, 7);
  EXPECT_EQ(h.stamp.nanosec, 256u);
  EXPECT_EQ(h.frame_id, "imu");
}

TEST(Cdr, ImuAlignsDoublesFromTheBody) {
  // Header ends at body offset 15 ("ab\0"); the first double is padded to offset 16.
  std::string m = bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0, 0xEE});
  for (int k = 0; k < 4 + 9 + 3 + 9 + 3 + 9; ++k) put_le_double(m, double(k));
  const Imu imu = decode<Imu>(m, "imu");
  EXPECT_EQ(imu.orientation.x, 0.0);
  EXPECT_EQ(imu.orientation.w, 3.0);
  EXPECT_EQ(imu.angular_velocity.x, 13.0);
  EXPECT_EQ(imu.linear_acceleration.z, 27.0);  // doubles 0-3, 4-12, 13-15, 16-24, 25-27
  EXPECT_EQ(imu.linear_acceleration_covariance[8], 36.0);
}

TEST(Cdr, TruncatedAndLyingMessagesAreErrors) {
  EXPECT_NE(error_of([] { decode_header(bytes({0, 1}), "t"); }).find("shorter"), std::string::npos);
  EXPECT_NE(error_of([] { decode_header(bytes({0, 1, 0, 0, 1, 0, 0, 0}), "t"); }).find("truncated"), std::string::npos);
  // A string claiming 1000 bytes.
  EXPECT_NE(error_of([] { decode_header(bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0xE8, 3, 0, 0, 'a'}), "t"); })
                .find("truncated"),
            std::string::npos);
  // A TFMessage claiming 2^32-1 transforms fails before allocating for them.
  EXPECT_NE(error_of([] { decode<TFMessage>(bytes({0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff}), "tf"); }).find("does not fit"),
            std::string::npos);
  EXPECT_NE(error_of([] { decode_header(bytes({7, 7, 0, 0}), "t"); }).find("not a CDR"), std::string::npos);
}

TEST(Cdr, EveryMessageRoundTrips) {
  Odometry o;
  o.header = {{12, 345}, "odom"};
  o.child_frame_id = "base_link";
  o.pose.position = {1, 2, 3};
  o.pose.orientation = {0, 0, 0.6, 0.8};
  o.pose_covariance[35] = 9;
  o.twist.angular.z = 0.5;
  const Odometry o2 = decode<Odometry>(encode(o), "");
  EXPECT_EQ(o2.child_frame_id, "base_link");
  EXPECT_EQ(o2.pose.orientation.z, 0.6);
  EXPECT_EQ(o2.pose_covariance[35], 9);
  EXPECT_EQ(o2.twist.angular.z, 0.5);

  TFMessage tf;
  // Built field by field: g++ 12 warns falsely (-Wmaybe-uninitialized) on the nested braces.
  auto add = [&](const char* child, Vector3 t, Quaternion q) {
    TransformStamped ts;
    ts.header.stamp = {1, 2};
    ts.header.frame_id = "base_link";
    ts.child_frame_id = child;
    ts.transform = {t, q};
    tf.transforms.push_back(ts);
  };
  add("lidar", {0.1, 0.2, 0.3}, {0, 0, 0, 1});
  add("imu", {-1, 0, 0}, {1, 0, 0, 0});
  const TFMessage tf2 = decode<TFMessage>(encode(tf), "");
  ASSERT_EQ(tf2.transforms.size(), 2u);
  EXPECT_EQ(tf2.transforms[1].child_frame_id, "imu");
  EXPECT_EQ(tf2.transforms[0].transform.translation.z, 0.3);

  CameraInfo ci;
  ci.header.frame_id = "cam";
  ci.width = 640;
  ci.distortion_model = "plumb_bob";
  ci.d = {0.1, 0.2, 0, 0, 0};
  ci.k[0] = 500;
  ci.p[11] = 1;
  ci.roi.do_rectify = true;
  const CameraInfo ci2 = decode<CameraInfo>(encode(ci), "");
  EXPECT_EQ(ci2.d.size(), 5u);
  EXPECT_EQ(ci2.k[0], 500);
  EXPECT_EQ(ci2.p[11], 1);
  EXPECT_TRUE(ci2.roi.do_rectify);

  Image im;
  im.height = 2;
  im.width = 3;
  im.encoding = "mono8";
  im.step = 3;
  im.data = "abcdef";
  EXPECT_EQ(decode<Image>(encode(im), "").data, "abcdef");
  CompressedImage cim;
  cim.format = "jpeg";
  cim.data = std::string("\xff\xd8\x00\x01", 4);
  EXPECT_EQ(decode<CompressedImage>(encode(cim), "").data, cim.data);

  GridMap g;
  g.resolution = 0.1;
  g.layers = {"elevation", "traversability"};
  g.data.resize(2);
  g.data[0].dim = {{"column_index", 2, 4}, {"row_index", 2, 2}};
  g.data[0].data = {1, 2, 3, 4};
  g.data[1].data = {0.5f};
  g.outer_start_index = 3;
  const GridMap g2 = decode<GridMap>(encode(g), "");
  EXPECT_EQ(g2.layers[1], "traversability");
  EXPECT_EQ(g2.data[0].dim[1].label, "row_index");
  EXPECT_EQ(g2.data[0].data[3], 4.0f);
  EXPECT_EQ(g2.outer_start_index, 3);

  Path p;
  p.header.frame_id = "map";
  p.poses.resize(3);
  p.poses[2].pose.position.x = 7;
  EXPECT_EQ(decode<Path>(encode(p), "").poses[2].pose.position.x, 7);
}

TEST(Cdr, TimeConversionsAreExactToTheNanosecond) {
  EXPECT_EQ(to_seconds(Time{12, 345678901}), 12.345678901);
  const Time t = from_seconds(1714741164.111822142);
  EXPECT_EQ(t.sec, 1714741164);
  EXPECT_NEAR(double(t.nanosec), 111822142.0, 300.0);  // double holds ~0.2 us at epoch scale
  EXPECT_EQ(from_nanoseconds(-1).sec, -1);
  EXPECT_EQ(from_nanoseconds(-1).nanosec, 999999999u);
}

// A big-endian PointCloud2 with Velodyne-style float `time`, an unknown extra field and a
// NaN point (is_dense false).
TEST(PointCloud2, BigEndianVelodyneLayout) {
  PointCloud2 m;
  m.header.stamp = {100, 500000000};
  m.width = 3;
  m.is_bigendian = true;
  m.is_dense = false;
  m.fields = {{"x", 0, PointField::FLOAT32, 1}, {"y", 4, PointField::FLOAT32, 1}, {"z", 8, PointField::FLOAT32, 1},
              {"intensity", 12, PointField::FLOAT32, 1}, {"ring", 16, PointField::UINT16, 1},
              {"time", 18, PointField::FLOAT32, 1}, {"weird", 22, PointField::INT8, 1}};
  m.point_step = 24;
  m.row_step = 72;
  auto be32 = [](std::string& s, std::uint32_t v) { for (int k = 3; k >= 0; --k) s.push_back(char((v >> (8 * k)) & 0xff)); };
  auto bef = [&](std::string& s, float f) { std::uint32_t v; std::memcpy(&v, &f, 4); be32(s, v); };
  for (int i = 0; i < 3; ++i) {
    std::string p;
    bef(p, i == 1 ? NAN : float(i)); bef(p, 2.0f * i); bef(p, -1.0f); bef(p, 10.0f + i);
    p.push_back(0); p.push_back(char(i + 5));
    bef(p, 0.01f * i);
    p.push_back(char(-3)); p.push_back(0);
    m.data += p;
  }
  const sylva::PointCloud c = to_point_cloud(decode<PointCloud2>(encode(m), ""), "test");
  ASSERT_EQ(c.size(), 2u);  // the NaN point is dropped
  EXPECT_EQ(c.stamp, 100.5);
  EXPECT_EQ(c.xyz[1].x(), 2.0);
  EXPECT_EQ(c.xyz[1].y(), 4.0);
  EXPECT_EQ(c.intensity[1], 12.0f);
  EXPECT_EQ(c.ring[1], 7);
  EXPECT_EQ(c.time[1], 0.02f);
  ASSERT_NE(c.extra("weird"), nullptr);
  EXPECT_EQ(c.extra("weird")->values[0], -3.0);
}

TEST(PointCloud2, OusterHesaiAndLivoxTimes) {
  sylva::PointCloud c;
  c.xyz = {{1, 2, 3}, {4, 5, 6}};
  c.time = {0.0f, 0.0999f};
  c.intensity = {1, 2};
  c.stamp = 50.25;
  // Ouster `t` uint32 ns round trip.
  const PointCloud2 ouster = to_point_cloud2(c, "os_sensor");
  EXPECT_EQ(ouster.fields[4].name, "t");
  const sylva::PointCloud o = to_point_cloud(ouster, "t");
  EXPECT_EQ(o.time[1], 0.0999f);
  EXPECT_EQ(o.stamp, 50.25);
  // Hesai: float64 absolute seconds; Livox: float64 absolute nanoseconds; header stamp 0.
  for (double scale : {1.0, 1e9}) {
    PointCloud2 m;
    m.width = 2;
    m.fields = {{"x", 0, PointField::FLOAT32, 1}, {"y", 4, PointField::FLOAT32, 1}, {"z", 8, PointField::FLOAT32, 1},
                {"timestamp", 16, PointField::FLOAT64, 1}};
    m.point_step = 24;
    m.data.assign(48, '\0');
    const double t0 = 1700000000.5 * scale, t1 = 1700000000.55 * scale;
    std::memcpy(m.data.data() + 16, &t0, 8);
    std::memcpy(m.data.data() + 40, &t1, 8);
    const sylva::PointCloud h = to_point_cloud(m, "hesai");
    EXPECT_NEAR(h.stamp, 1700000000.5, 1e-6);
    EXPECT_NEAR(h.time[1], 0.05, 1e-6);
  }
}

TEST(PointCloud2, BadLayoutsAreErrors) {
  PointCloud2 m;
  m.width = 10;
  m.point_step = 12;
  m.fields = {{"x", 0, PointField::FLOAT32, 1}, {"y", 4, PointField::FLOAT32, 1}, {"z", 8, PointField::FLOAT32, 1}};
  m.data.assign(50, '\0');  // needs 120
  EXPECT_NE(error_of([&] { to_point_cloud(m, "t"); }).find("fewer than"), std::string::npos);
  m.data.assign(120, '\0');
  m.fields[2].offset = 10;  // float at 10..14 > point_step 12
  EXPECT_NE(error_of([&] { to_point_cloud(m, "t"); }).find("past point_step"), std::string::npos);
  m.fields.pop_back();
  EXPECT_NE(error_of([&] { to_point_cloud(m, "t"); }).find("no x, y and z"), std::string::npos);
}
