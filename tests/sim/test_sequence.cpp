// The sylva sequence format (docs/formats.md) and `simulate_sequence` end to end.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva/core/classes.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/info.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using sylva::testing::error_of;
using sylva::testing::slurp;
using sylva::testing::TempDir;
namespace fs = std::filesystem;

TEST(SequenceFormat, MetaRoundTripsThroughYaml) {
  TempDir dir;
  io::SequenceMeta m;
  m.preset = "ugv-trail";
  m.seed = 42;
  m.frames = 7;
  m.lidar.model = "os1-64";
  m.lidar.T_base_lidar = {0.25, 0, 0.75, 0, 0, 0.7071067811865476, 0.7071067811865476};
  m.imu.rate_hz = 400;
  m.camera.enabled = true;
  m.camera.fx = 400.5;
  m.raster.rows = 3;
  io::write_sequence_meta(dir.path().string(), m);
  const io::SequenceMeta r = io::read_sequence_meta(dir.path().string());
  EXPECT_EQ(r.preset, "ugv-trail");
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.frames, 7);
  EXPECT_EQ(r.lidar.T_base_lidar, m.lidar.T_base_lidar);
  EXPECT_EQ(r.camera.fx, 400.5);
  EXPECT_TRUE(r.camera.enabled);
  // A typo in a hand-edited file is an error naming the key.
  sylva::testing::spit(dir.file("sequence.yaml"), slurp(dir.file("sequence.yaml")) + "lidr: 1\n");
  EXPECT_NE(error_of([&] { io::read_sequence_meta(dir.path().string()); }).find("unknown key 'lidr'"),
            std::string::npos);
}

TEST(SequenceFormat, ImuCsvRoundTripAndErrors) {
  TempDir dir;
  std::vector<ImuSample> s(3);
  for (int i = 0; i < 3; ++i) {
    s[i].t = 0.0025 * i;
    s[i].acc = {0.1 * i, -0.2, 9.81};
    s[i].gyro = {0.0, 0.01 * i, -0.3};
  }
  io::write_imu_csv(dir.file("imu.csv"), s);
  const auto r = io::read_imu_csv(dir.file("imu.csv"));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r[2].t, 0.005, 1e-12);
  EXPECT_NEAR(r[1].acc.x(), 0.1, 1e-9);
  EXPECT_NEAR(r[2].gyro.y(), 0.02, 1e-9);
  sylva::testing::spit(dir.file("bad.csv"), "t,ax,ay,az,gx,gy,gz\n0,1,2,3,4,5\n");
  EXPECT_EQ(error_of([&] { io::read_imu_csv(dir.file("bad.csv")); }),
            "IMU line has 6 values, expected 7 (" + dir.file("bad.csv") + ":2)");
  sylva::testing::spit(dir.file("order.csv"), "t,ax,ay,az,gx,gy,gz\n1,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n");
  EXPECT_NE(error_of([&] { io::read_imu_csv(dir.file("order.csv")); }).find("not increasing"), std::string::npos);
  // Asked to repair (issue 12): sorted back into time order, a repeated stamp dropped, counted.
  sylva::testing::spit(dir.file("late.csv"),
                       "t,ax,ay,az,gx,gy,gz\n0.1,1,0,0,0,0,0\n0.3,3,0,0,0,0,0\n0.2,2,0,0,0,0,0\n0.3,9,0,0,0,0,0\n0.4,4,0,0,0,0,0\n");
  std::size_t reordered = 0;
  const auto late = io::read_imu_csv(dir.file("late.csv"), &reordered);
  EXPECT_EQ(reordered, 2u);
  ASSERT_EQ(late.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(late[i].acc.x(), i + 1.0);  // 0.1 0.2 0.3 0.4, the first 0.3 kept
}

TEST(SequenceFormat, ScansStoreTimeAsNanoseconds) {
  TempDir dir;
  fs::create_directories(dir.path() / "scans");
  PointCloud c;
  c.stamp = 12.3;
  c.xyz = {{1, 2, 3}, {4, 5, 6}};
  c.intensity = {10, 20};
  c.time = {0.0f, 0.0999f};
  c.ring = {0, 63};
  c.label = {id(SemanticClass::Stem), id(SemanticClass::Grass)};
  io::write_sequence_scan(dir.path().string(), 4, c);
  const std::string header = slurp(io::sequence_scan_path(dir.path().string(), 4)).substr(0, 300);
  EXPECT_NE(header.find("property uint t\n"), std::string::npos) << header;
  const PointCloud r = io::read_sequence_scan(dir.path().string(), 4).cloud;
  EXPECT_NEAR(r.stamp, 12.3, 1e-9);
  EXPECT_NEAR(r.time[1], 0.0999, 1e-8);
  EXPECT_EQ(r.ring[1], 63);
  EXPECT_EQ(r.label[0], id(SemanticClass::Stem));
}

TEST(ImageIo, PngRoundTripAndNpyHeader) {
  TempDir dir;
  io::Image8 img{3, 2, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  io::write_png(dir.file("a.png"), img);
  const io::Image8 r = io::read_png(dir.file("a.png"));
  EXPECT_EQ(r.width, 3);
  EXPECT_EQ(r.height, 2);
  EXPECT_EQ(r.channels, 3);
  EXPECT_EQ(r.data, img.data);
  sylva::testing::spit(dir.file("bad.png"), "\x89PNG\r\n\x1a\nxxxx");
  EXPECT_NE(error_of([&] { io::read_png(dir.file("bad.png")); }).find("cannot decode PNG"), std::string::npos);

  io::write_npy(dir.file("a.npy"), std::vector<float>{1.5f, -2.0f, 3.0f, 4.0f, 5.0f, 6.0f}, 2, 3);
  const std::string npy = slurp(dir.file("a.npy"));
  // NumPy format 1.0: magic, version, little-endian header length, dict, padded to 64 bytes.
  ASSERT_EQ(npy.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t hlen = std::uint8_t(npy[8]) | (std::uint8_t(npy[9]) << 8);
  EXPECT_EQ((10 + hlen) % 64, 0u);
  EXPECT_NE(npy.find("'descr': '<f4'"), std::string::npos);
  EXPECT_NE(npy.find("'shape': (2, 3)"), std::string::npos);
  float first;
  std::memcpy(&first, npy.data() + 10 + hlen, 4);
  EXPECT_EQ(first, 1.5f);
  EXPECT_EQ(npy.size(), 10 + hlen + 24);
}

TEST(Simulate, SmallUgvSequenceIsCompleteAndDeterministic) {
  TempDir dir;
  sim::SimulateOptions opt;
  opt.preset = "ugv-trail";
  opt.frames = 3;
  opt.seed = 7;
  opt.camera = true;
  opt.out = dir.file("a");
  const sim::SimulateSummary s = sim::simulate_sequence(opt);
  EXPECT_EQ(s.frames, 3);
  EXPECT_GT(s.points, 3u * 20000u);
  const nlohmann::json info = io::describe(opt.out);
  EXPECT_EQ(info["kind"], "sylva-sequence");
  EXPECT_EQ(info["scans"], 3);
  EXPECT_EQ(info["camera"]["images"], 3);
  EXPECT_NEAR(info["imu"]["rate_hz_measured"].get<double>(), 400.0, 1.0);
  for (const char* f : {"gt/poses_imu.tum", "gt/poses_scan_end.tum", "gt/footprint.csv", "gt/elevation.npy",
                        "gt/traversable.npy"})
    EXPECT_TRUE(info["ground_truth"][f].get<bool>()) << f;
  EXPECT_FALSE(fs::exists(dir.file(".a.partial")));

  // Same seed and arguments -> byte-identical files.
  opt.out = dir.file("b");
  sim::simulate_sequence(opt);
  for (const auto& e : fs::recursive_directory_iterator(dir.file("a"))) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), dir.file("a"));
    EXPECT_EQ(slurp(e.path()), slurp(fs::path(dir.file("b")) / rel)) << rel;
  }
}

TEST(Simulate, BadOptionsAreErrors) {
  TempDir dir;
  sim::SimulateOptions opt;
  opt.out = dir.file("x");
  opt.preset = "moon-rover";
  EXPECT_NE(error_of([&] { sim::simulate_sequence(opt); }).find("unknown preset 'moon-rover'"), std::string::npos);
  opt.preset = "ugv-trail";
  opt.frames = 0;
  EXPECT_NE(error_of([&] { sim::simulate_sequence(opt); }).find("frames must be positive"), std::string::npos);
  EXPECT_FALSE(fs::exists(opt.out));
}

// Issue 20's mounting: --mount-height puts the sensor that high above the ground under the base
// (sequence.yaml's extrinsic says so, and the ground in the scans drops by the difference: same
// world, same path); self-returns add label-0 points on the body close to the sensor (the
// ugv-trail OS1-64 at 1.05 m cannot see its own chassis within its +-16.6 deg).
TEST(Simulate, MountingHeightAndSelfReturns) {
  TempDir dir;
  // Median height of the ground returns 7-15 m out, in the base frame (both mountings see that ring).
  const auto ground_in_base = [](const PointCloud& c, const SE3& T_base_lidar) {
    std::vector<double> z;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (const double r = c.xyz[i].head<2>().norm(); c.label[i] == id(SemanticClass::Ground) && r > 7 && r < 15)
        z.push_back((T_base_lidar * c.xyz[i]).z());
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    return z[z.size() / 2];
  };
  sim::SimulateOptions opt;
  opt.preset = "ugv-trail";
  opt.frames = 1;
  opt.seed = 7;
  opt.out = dir.file("default");
  sim::simulate_sequence(opt);
  opt.mount_height_m = 2.0;
  opt.out = dir.file("high");
  sim::simulate_sequence(opt);
  const double base_z = 0.3;  // ugv-trail's base height above the ground
  const auto T_of = [](const std::string& d) { return io::from_pose_array(io::read_sequence_meta(d).lidar.T_base_lidar); };
  const SE3 T_lo = T_of(dir.file("default")), T_hi = T_of(dir.file("high"));
  EXPECT_NEAR(T_hi.translation().z(), 2.0 - base_z, 1e-9);
  EXPECT_NEAR(T_lo.translation().z(), 0.75, 1e-9);  // the preset's
  const PointCloud lo = io::read_sequence_scan(dir.file("default"), 0).cloud;
  const PointCloud hi = io::read_sequence_scan(dir.file("high"), 0).cloud;
  // The same terrain under the same base: the same base-frame ground height from either mounting.
  EXPECT_NEAR(ground_in_base(lo, T_lo), ground_in_base(hi, T_hi), 0.1);
  EXPECT_NEAR(ground_in_base(hi, T_hi), -base_z, 0.5);
  // The meadow Warthog's rack behind its sensor: self-returns on by the preset, off on request.
  const auto self_returns = [](const PointCloud& c) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) n += c.label[i] == 0 && c.xyz[i].norm() < 2.5;
    return n;
  };
  sim::SimulateOptions meadow;
  meadow.preset = "ugv-meadow";
  meadow.frames = 1;
  meadow.seed = 7;
  meadow.out = dir.file("meadow");
  sim::simulate_sequence(meadow);
  EXPECT_GT(self_returns(io::read_sequence_scan(meadow.out, 0).cloud), 500u);
  meadow.self_returns = 0;
  meadow.out = dir.file("meadow-bare");
  sim::simulate_sequence(meadow);
  EXPECT_EQ(self_returns(io::read_sequence_scan(meadow.out, 0).cloud), 0u);
  opt.mount_height_m = 0.05;
  opt.out = dir.file("x");
  EXPECT_NE(error_of([&] { sim::simulate_sequence(opt); }).find("mount height"), std::string::npos);
}
