// Ouster pcap captures (libpcap records, IPv4 fragments, lidar + IMU packets), decoded with
// the real OS1-128 metadata of ../shared/data when present, else a built-in LEGACY 64 x 512.
#include <filesystem>

#include "fuzz_util.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva/ros/pcap.hpp"

namespace {
sylva::ros::OusterMetadata metadata() {
  const std::string real = SYLVA_SHARED_DATA "/ouster/OS-1-128_v2.3.0_1024x10.json";
  if (std::filesystem::exists(real)) return sylva::ros::read_ouster_metadata(real);
  sylva::ros::OusterMetadata m;
  m.columns_per_frame = 512, m.pixels_per_column = 64, m.column_last = 511;
  m.beam_altitude_deg.assign(64, 0.0);
  m.beam_azimuth_deg.assign(64, 0.0);
  for (int i = 0; i < 64; ++i) m.beam_altitude_deg[i] = 16.0 - 0.5 * i;
  return m;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sylva::ros::OusterMetadata meta = metadata();
  const sylva::fuzz::TempFile file(sylva::fuzz::bytes(data, size), ".pcap");
  sylva::fuzz::expect_sylva_error_only([&] { sylva::ros::read_ouster_pcap(file.path(), meta); });
  return 0;
}
