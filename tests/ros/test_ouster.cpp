// Ouster pcap + metadata JSON: the real captures of ../shared/data/ouster (flat and nested
// metadata, a column window, FuSa dual returns), a hand-built LEGACY packet whose point position
// is known in closed form, broken metadata, and `sylva info` on every capture.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ouster_writer.hpp"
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
const char* kWindowed = "ouster/windowed_frame1.pcap";
const char* kFusa = "ouster/OS-1-128_767798045_1024x10_20230712_120049.pcap";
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
  EXPECT_NE(error_of([&] { read_pcap_udp(ouster_test::pcap_file({}).substr(0, 12), "g"); }).find("truncated"), std::string::npos);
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
  sylva::testing::spit(dir.file("s.pcap"), ouster_test::pcap_file({{pkt, 7502}, {imu, 7503}}));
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

// Expected counts from the same independent python3 decode (RNG15: low 15 bits of the pixel's
// first 16-bit word; FuSa dual: that and the word at byte 4; columns with status bit 0 set).
TEST(Ouster, RealWindowedCaptureOfNestedMetadata) {
  SYLVA_REQUIRE_DATA(kWindowed);
  const std::string pcap = data(kWindowed).string();
  const std::string meta_path = find_ouster_metadata(pcap);
  EXPECT_NE(meta_path.find("windowed_frame1_0.json"), std::string::npos);
  const OusterMetadata meta = read_ouster_metadata(meta_path);
  EXPECT_EQ(meta.layout, "nested");
  EXPECT_EQ(meta.profile, OusterProfile::Rng15Rfl8Nir8);
  EXPECT_EQ(meta.columns_per_frame, 512);
  EXPECT_EQ(meta.column_first, 1);
  EXPECT_EQ(meta.column_last, 256);
  EXPECT_EQ(meta.udp_port_lidar, 53750);
  const OusterRecording rec = read_ouster_pcap(pcap, meta);
  EXPECT_EQ(rec.lidar_packets, 17u);
  ASSERT_EQ(rec.scans.size(), 1u);
  EXPECT_EQ(rec.scans[0].columns, 256);
  EXPECT_FALSE(rec.scans[0].partial());
  EXPECT_EQ(rec.scans[0].cloud.size(), 9246u);
  EXPECT_EQ(rec.imu.size(), 10u);
  EXPECT_TRUE(rec.notes.empty());
  // Columns 1..256 of 512 are encoder angles 360..180 deg: lidar y <= 0, so sensor y >= 0.
  const auto& c = rec.scans[0].cloud;
  std::size_t behind = 0;
  for (const auto& p : c.xyz) behind += p.y() < -0.5;
  EXPECT_LT(behind, c.size() / 50);
}

TEST(Ouster, RealFusaDualReturnCapture) {
  SYLVA_REQUIRE_DATA(kFusa);
  const std::string pcap = data(kFusa).string();
  const OusterMetadata meta = read_ouster_metadata(find_ouster_metadata(pcap));
  EXPECT_EQ(meta.profile, OusterProfile::FusaRng15Rfl8Nir8Dual);
  EXPECT_EQ(meta.header, OusterHeader::Fusa);
  EXPECT_EQ(meta.returns(), 2);
  EXPECT_EQ(meta.serial, 122246000293u);
  const OusterRecording rec = read_ouster_pcap(pcap, meta);
  EXPECT_EQ(rec.lidar_packets, 8u);
  EXPECT_EQ(rec.other_sensor_packets, 0u);  // the FuSa header's serial is the metadata's
  ASSERT_EQ(rec.scans.size(), 1u);
  const OusterScan& s = rec.scans[0];
  EXPECT_EQ(s.frame_id, 229u);
  EXPECT_EQ(s.columns, 128);
  EXPECT_TRUE(s.partial());
  EXPECT_EQ(s.cloud.size(), 17462u);
  EXPECT_EQ(s.second_returns, 1089u);
  s.cloud.check_consistent();
  EXPECT_EQ(rec.imu.size(), 2u);
}

// Broken or unsupported metadata: one line naming what is missing or unsupported, never the JSON
// library's text.
TEST(Ouster, MetadataErrorsNameTheField) {
  TempDir dir;
  ouster_test::Sensor s;
  nlohmann::json good = nlohmann::json::parse(ouster_test::metadata_json(s));
  const auto error_for = [&](const std::string& text) {
    sylva::testing::spit(dir.file("m.json"), text);
    return error_of([&] { read_ouster_metadata(dir.file("m.json")); });
  };
  const auto without = [&](const std::string& section, const std::string& key) {
    nlohmann::json j = good;
    j[section].erase(key);
    return error_for(j.dump());
  };
  const auto with = [&](const std::string& section, const std::string& key, const nlohmann::json& v) {
    nlohmann::json j = good;
    j[section][key] = v;
    return error_for(j.dump());
  };
  nlohmann::json no_size = good;
  no_size["lidar_data_format"].erase("columns_per_frame");
  no_size["config_params"].erase("lidar_mode");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {without("beam_intrinsics", "beam_altitude_angles"), "lacks beam_intrinsics.beam_altitude_angles"},
      {error_for(no_size.dump()), "lacks lidar_data_format.columns_per_frame and config_params.lidar_mode"},
      {with("lidar_data_format", "udp_profile_lidar", "RNG99_FUTURE"), "lidar profile RNG99_FUTURE is not supported"},
      {with("lidar_data_format", "udp_profile_imu", "IMU9"), "IMU profile IMU9 is not supported"},
      {with("lidar_data_format", "header_type", "TURBO"), "header_type TURBO is not supported"},
      {with("lidar_data_format", "columns_per_frame", "many"), "lidar_data_format.columns_per_frame is not an integer"},
      {with("lidar_data_format", "column_window", {0, 5000}), "column_window holds a column outside"},
      {with("beam_intrinsics", "beam_azimuth_angles", {1, 2}), "2 azimuth beam angles for 4 pixels"},
      {with("beam_intrinsics", "beam_altitude_angles", {{1, 2}, {3, 4}}), "per-pixel beam angles"},
      {with("lidar_intrinsics", "lidar_to_sensor_transform", {1, 0, 0}), "must be 16 numbers"},
      {with("config_params", "udp_port_lidar", 70000), "udp_port_lidar = 70000 is outside 0..65535"},
      {with("sensor_info", "prod_line", 7), "sensor_info.prod_line is not a string"},
      {error_for("{\"sensor_info\": "), "not valid JSON"},
      {error_for("[1, 2]"), "not a JSON object"},
      {error_for("{\"lidar_data_format\": 5}"), "lidar_data_format is not an object"},
  };
  for (const auto& [message, want] : cases) {
    EXPECT_NE(message.find(want), std::string::npos) << message;
    EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  // What the SDK defaults is not an error: a flat file without data_format (firmware 2.0).
  s.flat = true;
  nlohmann::json old = nlohmann::json::parse(ouster_test::metadata_json(s));
  old.erase("data_format");
  sylva::testing::spit(dir.file("old.json"), old.dump());
  const OusterMetadata m = read_ouster_metadata(dir.file("old.json"));
  EXPECT_EQ(m.columns_per_frame, 64);  // from lidar_mode "64x10"
  EXPECT_EQ(m.pixels_per_column, 4);   // from the beam angles
  EXPECT_EQ(m.profile, OusterProfile::Legacy);
}

// The acceptance command: `sylva info` decodes every capture of ../shared/data/ouster; broken
// metadata is one line "sylva: error: ..." without the JSON library's text.
TEST(Ouster, SylvaInfoOnEveryCapture) {
  SYLVA_REQUIRE_DATA("ouster");
  TempDir dir;
  std::size_t captures = 0;
  for (const auto& e : std::filesystem::directory_iterator(data("ouster"))) {
    if (e.path().extension() != ".pcap") continue;
    ++captures;
    EXPECT_EQ(sylva::testing::sylva_cli("info " + e.path().string(), dir), 0) << sylva::testing::slurp(dir.file("log"));
    const std::string out = sylva::testing::slurp(dir.file("log"));
    EXPECT_TRUE(std::regex_search(out, std::regex("scans: [1-9]"))) << out;
    EXPECT_EQ(out.find("note:"), std::string::npos) << out;
  }
  EXPECT_GE(captures, 3u);
  sylva::testing::spit(dir.file("m.json"), "{\"sensor_info\": {}, \"lidar_data_format\": {}}");
  EXPECT_EQ(sylva::testing::sylva_cli("info " + data(kFusa).string() + " --meta " + dir.file("m.json"), dir), 1);
  const std::string err = sylva::testing::slurp(dir.file("log"));
  EXPECT_EQ(err.rfind("sylva: error: Ouster metadata: lacks", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}
