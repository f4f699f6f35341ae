#pragma once
// Ouster lidar and IMU packets (pcap of the sensor's UDP stream) with the sensor's
// metadata JSON -> timed point clouds per scan and IMU samples. Profiles: LEGACY,
// RNG19_RFL8_SIG16_NIR16 (single return) and RNG15_RFL8_NIR8 (low data rate).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::ros {

enum class OusterProfile { Legacy, Rng19Rfl8Sig16Nir16, Rng15Rfl8Nir8 };

struct OusterMetadata {
  std::string prod_line, firmware, lidar_mode;
  OusterProfile profile = OusterProfile::Legacy;
  std::string profile_name = "LEGACY";
  int columns_per_frame = 0, columns_per_packet = 16, pixels_per_column = 0;
  int column_first = 0, column_last = 0;  // column_window
  std::vector<double> beam_altitude_deg, beam_azimuth_deg;
  // Beam origin offset from the lidar origin: x (the old lidar_origin_to_beam_origin_mm)
  // and z (newer firmware's beam_to_lidar_transform), millimetres.
  double beam_offset_x_mm = 0.0, beam_offset_z_mm = 0.0;
  Eigen::Matrix4d lidar_to_sensor = Eigen::Matrix4d::Identity();  // translation in mm
  Eigen::Matrix4d imu_to_sensor = Eigen::Matrix4d::Identity();    // translation in mm
  int udp_port_lidar = 7502, udp_port_imu = 7503;
};

// Both the flat (firmware 2.x) and the nested "sensor_info"/"beam_intrinsics" layouts.
OusterMetadata read_ouster_metadata(const std::string& path);
// The JSON beside a pcap: same stem, else the one whose stem is the longest prefix of the
// pcap's stem (the SDK names captures "<meta stem>_<suffix>.pcap"), else the only .json there.
std::string find_ouster_metadata(const std::string& pcap_path);

struct OusterScan {
  std::uint32_t frame_id = 0;
  PointCloud cloud;  // sensor frame, metres; time relative to stamp (first column); ring = beam
  int columns = 0;   // valid columns received
  std::size_t pixels = 0;  // columns * beams, returns or not
};

struct OusterRecording {
  std::vector<OusterScan> scans;
  std::vector<ImuSample> imu;  // IMU frame, SI units, sensor clock
  std::size_t lidar_packets = 0, imu_packets = 0, other_packets = 0, bad_packets = 0;
};

// Decodes every lidar and IMU packet of the capture (ports from the metadata; packets on
// other ports are recognised by their size). Points with no return (range 0) are dropped.
OusterRecording read_ouster_pcap(const std::string& pcap_path, const OusterMetadata& meta);

}  // namespace sylva::ros
