// Every lidar profile of the user manual, round trip: packets written from the manual's tables
// (ouster_writer.cpp), decoded, and the points' xyz, range, reflectivity, beam, time and return
// compared with what was written.
#include <gtest/gtest.h>

#include "ouster_writer.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva_testing.hpp"

using namespace sylva::ros;
using namespace ouster_test;
using sylva::testing::TempDir;

namespace {

struct Written {
  int measurement_id, beam;
  std::uint32_t range_mm, reflectivity;
  double t;
};

// Ranges up to the largest the profile can send; beam 2 has no return.
std::vector<Column> columns_for(const ProfileSpec& p, int beams) {
  const std::uint32_t top = std::uint32_t(((1ULL << p.range.bits) - 1) * std::uint64_t(p.range.unit_mm));
  const std::uint32_t ranges[4] = {8000, 123456, 0, top};
  const std::uint32_t second[4] = {0, 30000, 0, 16000};
  std::vector<Column> cols;
  for (int c = 0; c < 3; ++c) {
    Column k{7000000000ULL + std::uint64_t(c) * 1562500, 5 + c, c < 2, {}};  // the third column is invalid
    for (int i = 0; i < beams; ++i) {
      Pixel px{ranges[i] ? ranges[i] - std::uint32_t(c * 8) : 0, std::uint32_t(7 + 60 * i + c), 0, 0};
      if (p.range2.bits) px.range2_mm = second[i], px.reflectivity2 = std::uint32_t(99 - i);
      k.pixels.push_back(px);
    }
    cols.push_back(k);
  }
  return cols;
}

// What the decoder must give, in its order: first returns by column and beam, then second returns.
std::vector<Written> expected(const std::vector<Column>& cols) {
  std::vector<Written> first, second;
  for (const Column& c : cols) {
    if (!c.valid) continue;
    const double t = double(c.ns - cols.front().ns) * 1e-9;
    for (std::size_t i = 0; i < c.pixels.size(); ++i) {
      const Pixel& p = c.pixels[i];
      if (p.range_mm) first.push_back({c.measurement_id, int(i), p.range_mm, p.reflectivity, t});
      if (p.range2_mm) second.push_back({c.measurement_id, int(i), p.range2_mm, p.reflectivity2, t});
    }
  }
  first.insert(first.end(), second.begin(), second.end());
  return first;
}

OusterRecording round_trip(const Sensor& s, const std::vector<std::string>& packets, const TempDir& dir) {
  sylva::testing::spit(dir.file("s.json"), metadata_json(s));
  std::vector<Datagram> d;
  for (const std::string& p : packets) d.push_back({p, s.lidar_port});
  sylva::testing::spit(dir.file("s.pcap"), pcap_file(d));
  return read_ouster_pcap(dir.file("s.pcap"), read_ouster_metadata(dir.file("s.json")));
}

class OusterProfileRoundTrip : public ::testing::TestWithParam<ProfileSpec> {};

TEST_P(OusterProfileRoundTrip, PointsMatchWhatWasWritten) {
  const ProfileSpec& p = GetParam();
  Sensor s;
  s.profile = p.name;
  s.flat = p.name == "LEGACY";  // LEGACY sensors wrote the flat layout
  TempDir dir;
  const std::vector<Column> cols = columns_for(p, s.beams);
  const OusterRecording rec = round_trip(s, {lidar_packet(s, 42, cols)}, dir);
  const OusterMetadata m = read_ouster_metadata(dir.file("s.json"));
  EXPECT_EQ(m.profile_name, p.name);
  EXPECT_EQ(m.returns(), p.range2.bits ? 2 : 1);
  EXPECT_EQ(m.header, p.name == "LEGACY" ? OusterHeader::Legacy : s.fusa() ? OusterHeader::Fusa : OusterHeader::Standard);
  ASSERT_EQ(rec.lidar_packets, 1u);
  ASSERT_EQ(rec.scans.size(), 1u);
  const OusterScan& scan = rec.scans[0];
  EXPECT_EQ(scan.frame_id, 42u);
  EXPECT_EQ(scan.columns, 2);
  EXPECT_TRUE(scan.partial());
  const std::vector<Written> want = expected(cols);
  const auto& c = scan.cloud;
  ASSERT_EQ(c.size(), want.size());
  c.check_consistent();
  EXPECT_EQ(scan.second_returns, p.range2.bits ? 4u : 0u);
  const sylva::ExtraField* ret = c.extra("return");
  ASSERT_EQ(ret != nullptr, p.range2.bits > 0);
  for (std::size_t k = 0; k < want.size(); ++k) {
    const Written& w = want[k];
    SCOPED_TRACE("point " + std::to_string(k));
    EXPECT_LT((c.xyz[k] - expected_point(s, w.beam, w.measurement_id, w.range_mm)).norm(), 1e-9);
    EXPECT_NEAR(range_of(s, c.xyz[k], w.measurement_id), double(w.range_mm), 1e-6);
    EXPECT_EQ(c.intensity[k], float(w.reflectivity));
    EXPECT_EQ(c.ring[k], w.beam);
    EXPECT_NEAR(c.time[k], w.t, 1e-9);
    if (ret) {
      EXPECT_EQ(ret->values[k], k < want.size() - scan.second_returns ? 1.0 : 2.0);
    }
  }
  EXPECT_DOUBLE_EQ(c.stamp, 7.0);
}

INSTANTIATE_TEST_SUITE_P(Manual, OusterProfileRoundTrip, ::testing::ValuesIn(profile_specs()),
                         [](const auto& info) { return info.param.name; });

}  // namespace

// Firmware 3.2 sends FuSa headers with any profile when lidar_data_format.header_type says so.
TEST(OusterProfiles, FusaHeaderWithAStandardProfile) {
  Sensor s;
  s.header_type = "FUSA";
  s.serial = 992108000265;
  TempDir dir;
  const OusterRecording rec = round_trip(s, {lidar_packet_run(s, 70000, 0, 1000), lidar_packet_run(s, 70000, 16, 1000)}, dir);
  ASSERT_EQ(rec.scans.size(), 1u);
  EXPECT_EQ(rec.scans[0].frame_id, 70000u);  // FuSa frame ids are 32 bits
  EXPECT_EQ(rec.scans[0].columns, 32);
  EXPECT_EQ(rec.other_sensor_packets, 0u);  // the serial at FuSa's offset matched
}

// The flat layout of firmware 2.0-2.3 and the nested one of 2.4 on say the same.
TEST(OusterProfiles, FlatAndNestedMetadataAgree) {
  TempDir dir;
  Sensor s;
  s.window_first = 8;
  s.window_last = 40;
  sylva::testing::spit(dir.file("nested.json"), metadata_json(s));
  s.flat = true;
  sylva::testing::spit(dir.file("flat.json"), metadata_json(s));
  const OusterMetadata a = read_ouster_metadata(dir.file("nested.json")), b = read_ouster_metadata(dir.file("flat.json"));
  EXPECT_EQ(a.layout, "nested");
  EXPECT_EQ(b.layout, "flat");
  for (const OusterMetadata* m : {&a, &b}) {
    EXPECT_EQ(m->columns_per_frame, 64);
    EXPECT_EQ(m->pixels_per_column, 4);
    EXPECT_EQ(m->window_columns(), 33);
    EXPECT_EQ(m->serial, 122246000293u);
    EXPECT_EQ(m->init_id, 390076u);
    EXPECT_EQ(m->fps, 10);
    EXPECT_DOUBLE_EQ(m->beam_offset_z_mm, 4.0);
    EXPECT_DOUBLE_EQ(m->lidar_to_sensor(2, 3), 36.18);
    EXPECT_DOUBLE_EQ(m->imu_to_sensor(1, 3), -11.775);
  }
  EXPECT_EQ(a.beam_altitude_deg, b.beam_altitude_deg);
}
