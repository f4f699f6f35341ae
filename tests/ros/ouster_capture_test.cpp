// What a capture holds beside one sensor's clean frames: partial, reordered and repeated frames,
// column windows, several sensors (ports, serials, addresses), IMU packets of both profiles,
// IMU-only captures, CRCs, and metadata under other names.
#include <gtest/gtest.h>

#include "ouster_writer.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using namespace ouster_test;
using sylva::testing::error_of;
using sylva::testing::TempDir;

namespace {
constexpr std::uint32_t kIpA = 0xA9FE0002, kIpB = 0xA9FE0003;

OusterRecording decode(const Sensor& meta, const std::vector<Datagram>& d, const TempDir& dir, const std::string& sensor = "") {
  sylva::testing::spit(dir.file("c.json"), metadata_json(meta));
  sylva::testing::spit(dir.file("c.pcap"), pcap_file(d));
  return read_ouster_pcap(dir.file("c.pcap"), read_ouster_metadata(dir.file("c.json")), sensor);
}

bool has_note(const OusterRecording& r, const std::string& text) {
  for (const std::string& n : r.notes)
    if (n.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

// Window 16..47 of 64 columns (two packets a frame). The capture starts in frame 7's second half,
// repeats a packet, ends in frame 9's first half, and frame 8's second packet comes after frame 9's
// first: three scans, the outer two partial, nothing counted twice.
TEST(OusterCapture, PartialRepeatedAndReorderedFramesInAColumnWindow) {
  Sensor s;
  s.window_first = 16;
  s.window_last = 47;
  TempDir dir;
  const std::vector<Datagram> d = {{lidar_packet_run(s, 7, 32, 0)},   {lidar_packet_run(s, 8, 16, 100000000)},
                                   {lidar_packet_run(s, 8, 16, 100000000)}, {lidar_packet_run(s, 9, 16, 200000000)},
                                   {lidar_packet_run(s, 8, 32, 100000000)}};
  const OusterRecording rec = decode(s, d, dir);
  ASSERT_EQ(rec.scans.size(), 3u);
  EXPECT_EQ(rec.scans[0].frame_id, 7u);
  EXPECT_EQ(rec.scans[1].frame_id, 8u);
  EXPECT_EQ(rec.scans[2].frame_id, 9u);
  EXPECT_EQ(rec.scans[1].columns, 32);
  EXPECT_EQ(rec.scans[1].window_columns, 32);
  EXPECT_FALSE(rec.scans[1].partial());
  EXPECT_TRUE(rec.scans[0].partial());
  EXPECT_TRUE(rec.scans[2].partial());
  EXPECT_EQ(rec.scans[1].cloud.size(), 32u * 4u);
  EXPECT_EQ(rec.duplicate_columns, 16u);
  EXPECT_NEAR(rec.scans[1].cloud.stamp, 0.1 + 16e-3, 1e-12);  // its first column, not its first packet's
  s.window_first = 56;
  s.window_last = 7;  // wraps past column 0
  sylva::testing::spit(dir.file("w.json"), metadata_json(s));
  EXPECT_EQ(read_ouster_metadata(dir.file("w.json")).window_columns(), 16);
}

// Two sensors: A (the metadata's) on 7502, B on 7504, both IMUs on 7503.
TEST(OusterCapture, SensorsByPortSerialAndAddress) {
  Sensor a, b;
  b.serial = 992108000265;
  b.lidar_port = 7504;
  std::vector<Datagram> d;
  for (int f = 0; f < 2; ++f)
    for (int c = 0; c < 64; c += 16) {
      d.push_back({lidar_packet_run(a, std::uint32_t(f), c, 0), a.lidar_port, kIpA});
      d.push_back({lidar_packet_run(b, std::uint32_t(f), c, 0), b.lidar_port, kIpB});
    }
  d.push_back({legacy_imu_packet(1000, {0, 0, 1}, {0, 0, 0}), 7503, kIpA});
  d.push_back({legacy_imu_packet(2000, {0, 0, -1}, {0, 0, 0}), 7503, kIpB});
  TempDir dir;
  const OusterRecording ra = decode(a, d, dir);
  EXPECT_EQ(ra.lidar_port, 7502);
  EXPECT_EQ(ra.scans.size(), 2u);
  EXPECT_EQ(ra.lidar_packets, 8u);
  ASSERT_EQ(ra.imu.size(), 1u);  // B's IMU packet comes from B's address
  EXPECT_GT(ra.imu[0].acc.z(), 9.0);
  EXPECT_EQ(ra.other_sensor_packets, 9u);
  for (const std::string& pick : {std::string("7504"), std::to_string(b.serial), std::string("169.254.0.3")}) {
    const OusterRecording rb = decode(a, d, dir, pick);
    EXPECT_EQ(rb.lidar_port, 7504) << pick;
    EXPECT_EQ(rb.lidar_packets, 8u) << pick;
    ASSERT_EQ(rb.imu.size(), 1u) << pick;
    EXPECT_LT(rb.imu[0].acc.z(), -9.0) << pick;
  }
  EXPECT_NE(error_of([&] { decode(a, d, dir, "7777"); }).find("7502, 7504"), std::string::npos);
  EXPECT_NE(error_of([&] { decode(a, d, dir, "123456789012"); }).find("serial number 123456789012"), std::string::npos);
  EXPECT_NE(error_of([&] { decode(a, d, dir, "port seven"); }).find("--sensor"), std::string::npos);
  // Nothing on the metadata's port: the only other port is taken, with a note; two are an error.
  Sensor elsewhere = a;
  elsewhere.lidar_port = 9000;
  std::vector<Datagram> only_b;
  for (const Datagram& x : d)
    if (x.src_ip == kIpB) only_b.push_back(x);
  const OusterRecording fallback = decode(elsewhere, only_b, dir);
  EXPECT_EQ(fallback.lidar_port, 7504);
  EXPECT_TRUE(has_note(fallback, "no lidar packets on the metadata's port 9000"));
  EXPECT_NE(error_of([&] { decode(elsewhere, d, dir); }).find("choose one with --sensor"), std::string::npos);
}

// Same port, two sensors: the serial number in the packet header says which are whose.
TEST(OusterCapture, SamePortsToldApartBySerialOrAddress) {
  Sensor a, b;
  b.serial = 992108000265;
  std::vector<Datagram> d;
  for (int c = 0; c < 64; c += 16) {
    d.push_back({lidar_packet_run(a, 3, c, 0), 7502, kIpA});
    d.push_back({lidar_packet_run(b, 5, c, 0), 7502, kIpB});
  }
  TempDir dir;
  const OusterRecording ra = decode(a, d, dir);
  ASSERT_EQ(ra.scans.size(), 1u);
  EXPECT_EQ(ra.scans[0].frame_id, 3u);
  EXPECT_EQ(ra.other_sensor_packets, 4u);
  // LEGACY packets carry no serial: the first source, with a note naming how to pick the other.
  Sensor la = a, lb = b;
  la.profile = lb.profile = "LEGACY";
  std::vector<Datagram> legacy;
  for (int c = 0; c < 64; c += 16) {
    legacy.push_back({lidar_packet_run(la, 3, c, 0), 7502, kIpA});
    legacy.push_back({lidar_packet_run(lb, 5, c, 0), 7502, kIpB});
  }
  const OusterRecording first = decode(la, legacy, dir);
  ASSERT_EQ(first.scans.size(), 1u);
  EXPECT_EQ(first.scans[0].frame_id, 3u);
  EXPECT_TRUE(has_note(first, "--sensor ADDRESS"));
  const OusterRecording second = decode(la, legacy, dir, "169.254.0.3");
  ASSERT_EQ(second.scans.size(), 1u);
  EXPECT_EQ(second.scans[0].frame_id, 5u);
}

// A sensor with udp_profile_lidar OFF sends IMU packets only; ACCEL32_GYRO32_NMEA packs several
// measurements, the invalid ones skipped.
TEST(OusterCapture, ImuOnlyAndAccel32Gyro32NmeaPackets) {
  Sensor s;
  s.profile = "OFF";
  TempDir dir;
  std::vector<Datagram> d;
  for (int k = 0; k < 5; ++k) d.push_back({legacy_imu_packet(std::uint64_t(k) * 10000000, {0, 0, 1}, {90, 0, 0}), 7503});
  const OusterRecording legacy = decode(s, d, dir);
  EXPECT_TRUE(legacy.scans.empty());
  ASSERT_EQ(legacy.imu.size(), 5u);
  EXPECT_NEAR(legacy.imu[1].t, 0.01, 1e-12);  // the gyro's stamp
  EXPECT_NEAR(legacy.imu[0].acc.z(), 9.80665, 1e-5);
  EXPECT_NEAR(legacy.imu[0].gyro.x(), M_PI / 2, 1e-6);
  s.profile = "RNG19_RFL8_SIG16_NIR16";
  s.imu_profile = "ACCEL32_GYRO32_NMEA";
  s.imu_per_packet = 3;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const std::vector<ImuMeasurement> ms = {{1000, true, {1, 0, 0}, {0, 45, 0}}, {2000, false, zero, zero}, {3000, true, {0, 1, 0}, zero}};
  Sensor other = s;
  other.serial = 7;
  const OusterRecording nmea = decode(s, {{nmea_imu_packet(s, ms), 7503}, {nmea_imu_packet(other, ms), 7503}}, dir);
  ASSERT_EQ(nmea.imu.size(), 2u);  // the other sensor's packet is not this one's
  EXPECT_EQ(nmea.imu_packets, 1u);
  EXPECT_NEAR(nmea.imu[0].acc.x(), 9.80665, 1e-5);
  EXPECT_NEAR(nmea.imu[0].gyro.y(), M_PI / 4, 1e-6);
  EXPECT_NEAR(nmea.imu[1].t, 3e-6, 1e-15);
  s.imu_per_packet = 0;
  sylva::testing::spit(dir.file("bad.json"), metadata_json(s));
  EXPECT_NE(error_of([&] { read_ouster_metadata(dir.file("bad.json")); }).find("imu_data_format.imu_measurements_per_packet"),
            std::string::npos);
}

// Firmware 3.1 ends a packet with a CRC-64: a packet whose CRC does not match is damaged.
TEST(OusterCapture, CrcOfFirmware31) {
  EXPECT_EQ(crc64_xz("123456789"), 0x995DC9BBDF1939FAULL);  // the catalogue's check value of CRC-64/XZ
  Sensor s;
  std::vector<Column> cols(1, Column{5, 0, true, {{1000, 1, 0, 0}, {2000, 2, 0, 0}, {0, 0, 0, 0}, {3000, 3, 0, 0}}});
  std::string bad = lidar_packet(s, 1, cols, true);
  bad[100] ^= 0x10;
  TempDir dir;
  const OusterRecording rec = decode(s, {{lidar_packet(s, 1, cols, true)}, {bad}}, dir);
  EXPECT_EQ(rec.lidar_packets, 1u);
  EXPECT_EQ(rec.bad_packets, 1u);
  ASSERT_EQ(rec.scans.size(), 1u);
  EXPECT_EQ(rec.scans[0].cloud.size(), 3u);
}

// Metadata beside the pcap under another name; several: the one whose packets are in the capture.
TEST(OusterCapture, MetadataFoundBesideThePcap) {
  TempDir dir;
  Sensor a, b;
  b.lidar_port = 7504;
  b.serial = 5;
  sylva::testing::spit(dir.file("rec.pcap"), pcap_file({{lidar_packet_run(b, 1, 0, 0), 7504}}));
  sylva::testing::spit(dir.file("rec_0.json"), metadata_json(b));
  EXPECT_EQ(find_ouster_metadata(dir.file("rec.pcap")), dir.file("rec_0.json"));
  std::filesystem::rename(dir.file("rec_0.json"), dir.file("rec.2.json"));
  sylva::testing::spit(dir.file("rec.1.json"), metadata_json(a));
  EXPECT_EQ(find_ouster_metadata(dir.file("rec.pcap")), dir.file("rec.2.json"));
  sylva::testing::spit(dir.file("notes.json"), "{\"not\": \"ouster\"}");
  std::filesystem::rename(dir.file("rec.pcap"), dir.file("drive.pcap"));
  EXPECT_EQ(find_ouster_metadata(dir.file("drive.pcap")), dir.file("rec.2.json"));  // by its packets
  std::filesystem::remove(dir.file("rec.2.json"));
  EXPECT_NE(error_of([&] { find_ouster_metadata(dir.file("drive.pcap")); }).find("--meta"), std::string::npos);
}
