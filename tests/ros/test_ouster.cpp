// Ouster pcap + metadata JSON: the real OS1-128 capture (RNG15_RFL8_NIR8), and a hand-built
// LEGACY packet whose point position is known in closed form.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "sylva/io/byte_reader.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva/ros/pcap.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using sylva::testing::data;
using sylva::testing::error_of;
using sylva::testing::TempDir;

namespace {
const char* kPcap = "ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap";

// One Ethernet/IPv4/UDP capture record around `payload`.
std::string pcap_record(const std::string& payload, std::uint16_t port) {
  std::string udp;
  sylva::io::append<std::uint16_t>(udp, 7502, sylva::io::Endian::Big);
  sylva::io::append<std::uint16_t>(udp, port, sylva::io::Endian::Big);
  sylva::io::append<std::uint16_t>(udp, std::uint16_t(8 + payload.size()), sylva::io::Endian::Big);
  sylva::io::append<std::uint16_t>(udp, 0, sylva::io::Endian::Big);
  udp += payload;
  std::string ip(20, '\0');
  ip[0] = 0x45;
  const std::uint16_t total = std::uint16_t(20 + udp.size());
  ip[2] = char(total >> 8);
  ip[3] = char(total & 0xff);
  ip[9] = 17;
  std::string eth(12, '\x11');
  eth.push_back(0x08);  // IPv4
  eth.push_back(0x00);
  const std::string frame = eth + ip + udp;
  std::string rec;
  sylva::io::append<std::uint32_t>(rec, 1000);
  sylva::io::append<std::uint32_t>(rec, 0);
  sylva::io::append<std::uint32_t>(rec, std::uint32_t(frame.size()));
  sylva::io::append<std::uint32_t>(rec, std::uint32_t(frame.size()));
  return rec + frame;
}

std::string pcap_header() {
  std::string h;
  sylva::io::append<std::uint32_t>(h, 0xa1b2c3d4);
  sylva::io::append<std::uint16_t>(h, 2);
  sylva::io::append<std::uint16_t>(h, 4);
  h.append(8, '\0');
  sylva::io::append<std::uint32_t>(h, 65535);
  sylva::io::append<std::uint32_t>(h, 1);  // Ethernet
  return h;
}
}  // namespace

// Expected counts from an independent python3 decode of the same file (struct.unpack of the
// RNG15 pixels: range = low 15 bits != 0, columns with status bit 0 set).
TEST(Ouster, RealCaptureHasThreeScansAndThirtyImuSamples) {
  SYLVA_REQUIRE_DATA(kPcap);
  const std::string pcap = data(kPcap).string();
  const std::string meta_path = find_ouster_metadata(pcap);
  EXPECT_NE(meta_path.find("OS-1-128_v2.3.0_1024x10.json"), std::string::npos);
  const OusterMetadata meta = read_ouster_metadata(meta_path);
  EXPECT_EQ(meta.profile, OusterProfile::Rng15Rfl8Nir8);
  EXPECT_EQ(meta.pixels_per_column, 128);
  EXPECT_EQ(meta.columns_per_frame, 1024);
  const OusterRecording rec = read_ouster_pcap(pcap, meta);
  ASSERT_EQ(rec.scans.size(), 3u);
  EXPECT_EQ(rec.lidar_packets, 192u);
  EXPECT_EQ(rec.scans[0].frame_id, 1795u);
  EXPECT_EQ(rec.scans[0].cloud.size(), 107647u);
  EXPECT_EQ(rec.scans[1].cloud.size(), 107357u);
  EXPECT_EQ(rec.scans[2].cloud.size(), 107532u);
  for (const auto& s : rec.scans) {
    EXPECT_EQ(s.columns, 1024);
    s.cloud.check_consistent();
    const auto [lo, hi] = std::minmax_element(s.cloud.time.begin(), s.cloud.time.end());
    EXPECT_GE(*lo, 0.0f);
    EXPECT_LT(*hi, 0.1f);  // 10 Hz
    EXPECT_GT(*hi, 0.09f);
    // Sensor frame: the lidar origin is 36.18 mm above the sensor origin; ranges of a
    // handheld OS1 indoors/outdoors stay well under its 120 m.
    for (std::size_t i = 0; i < s.cloud.size(); i += 97) {
      const double r = (s.cloud.xyz[i] - Eigen::Vector3d(0, 0, 0.03618)).norm();
      ASSERT_GT(r, 0.0);
      ASSERT_LT(r, 130.0);
      ASSERT_LT(s.cloud.ring[i], 128);
    }
  }
  EXPECT_NEAR(rec.scans[1].cloud.stamp - rec.scans[0].cloud.stamp, 0.1, 0.002);
  ASSERT_EQ(rec.imu.size(), 30u);
  EXPECT_NEAR((rec.imu.back().t - rec.imu.front().t) / 29.0, 0.01, 0.001);  // 100 Hz
  for (const auto& s : rec.imu) {
    EXPECT_NEAR(s.acc.norm(), 9.80665, 1.5);  // 1.0-1.1 g in python's decode: a handheld sensor
    EXPECT_LT(s.gyro.norm(), 1.0);
  }
}

TEST(Ouster, TruncatedCaptureIsAnError) {
  SYLVA_REQUIRE_DATA(kPcap);
  TempDir dir;
  const std::string cut = sylva::testing::truncated_copy(data(kPcap), 100000, dir, "cut.pcap");
  const OusterMetadata meta = read_ouster_metadata(find_ouster_metadata(data(kPcap).string()));
  EXPECT_NE(error_of([&] { read_ouster_pcap(cut, meta); }).find("truncated"), std::string::npos);
  EXPECT_NE(error_of([&] { read_pcap_udp(pcap_header().substr(0, 12), "g"); }).find("truncated"), std::string::npos);
  EXPECT_NE(error_of([&] { read_pcap_udp(std::string(24, 'x'), "g"); }).find("not a pcap"), std::string::npos);
  EXPECT_NE(error_of([&] { find_ouster_metadata(dir.file("cut.pcap")); }).find("--meta"), std::string::npos);
}

// LEGACY: 16 columns of (16-byte header, 12-byte pixels, 4-byte status). Beam 0 points
// straight out (altitude 0, azimuth 0); column measurement id 256 of 1024 has encoder
// angle 2 pi (1 - 1/4) = -90 deg, so a 10 m return lies at (0, -10, 0) in the lidar frame,
// then lidar_to_sensor adds 1 m in z. Beam 1 has a 5 m return at altitude 90 deg.
TEST(Ouster, LegacyPacketGeometry) {
  TempDir dir;
  const int H = 2, C = 16, W = 1024;
  const std::string meta = R"({"data_format": {"columns_per_frame": 1024, "columns_per_packet": 16, "pixels_per_column": 2,
    "udp_profile_lidar": "LEGACY"}, "beam_altitude_angles": [0, 90], "beam_azimuth_angles": [0, 0],
    "lidar_origin_to_beam_origin_mm": 0, "lidar_to_sensor_transform": [1,0,0,0, 0,1,0,0, 0,0,1,1000, 0,0,0,1],
    "imu_to_sensor_transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "prod_line": "OS-1-2"})";
  sylva::testing::spit(dir.file("s.json"), meta);
  std::string pkt;
  for (int c = 0; c < C; ++c) {
    std::string col;
    sylva::io::append<std::uint64_t>(col, 5000000000ULL + std::uint64_t(c) * 97656);  // ns
    sylva::io::append<std::uint16_t>(col, std::uint16_t(256 + c));                     // measurement id
    sylva::io::append<std::uint16_t>(col, 42);                                          // frame id
    sylva::io::append<std::uint32_t>(col, 0);                                           // encoder
    for (int i = 0; i < H; ++i) {
      sylva::io::append<std::uint32_t>(col, c == 0 ? (i == 0 ? 10000u : 5000u) : 0u);  // range mm
      sylva::io::append<std::uint16_t>(col, 77);                                     // reflectivity
      col.append(6, '\0');
    }
    sylva::io::append<std::uint32_t>(col, 0xffffffffu);  // valid
    pkt += col;
  }
  std::string imu(48, '\0');
  const float g = 1.0f;
  std::memcpy(imu.data() + 32, &g, 4);  // az = 1 g
  sylva::testing::spit(dir.file("s.pcap"), pcap_header() + pcap_record(pkt, 7502) + pcap_record(imu, 7503));
  const OusterMetadata m = read_ouster_metadata(find_ouster_metadata(dir.file("s.pcap")));
  EXPECT_EQ(m.profile, OusterProfile::Legacy);
  const OusterRecording rec = read_ouster_pcap(dir.file("s.pcap"), m);
  ASSERT_EQ(rec.scans.size(), 1u) << rec.lidar_packets << " lidar, " << rec.imu_packets << " imu, " << rec.other_packets;
  const auto& c = rec.scans[0].cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(rec.scans[0].frame_id, 42u);
  EXPECT_NEAR(c.xyz[0].x(), 0.0, 1e-9);
  EXPECT_NEAR(c.xyz[0].y(), -10.0, 1e-9);
  EXPECT_NEAR(c.xyz[0].z(), 1.0, 1e-9);
  EXPECT_NEAR(c.xyz[1].z(), 6.0, 1e-9);
  EXPECT_EQ(c.intensity[0], 77.0f);
  EXPECT_EQ(c.ring[1], 1);
  EXPECT_EQ(c.stamp, 5.0);
  ASSERT_EQ(rec.imu.size(), 1u);
  EXPECT_NEAR(rec.imu[0].acc.z(), 9.80665, 1e-6);
  (void)W;
}
