#pragma once
// Ouster lidar and IMU packets (pcap of the sensor's UDP stream) with the sensor's
// metadata JSON -> timed point clouds per scan and IMU samples.
//
// Every lidar UDP profile of the Ouster sensor user manual ("Lidar Data Format", firmware
// 2.x to 3.x: single, dual-return, low-data-rate, FuSa, zone and RGB profiles), the FuSa and
// standard packet headers, both IMU profiles, column (azimuth) windows, partial first and last
// frames, and captures holding several sensors. Metadata in the nested layout of current
// firmware and in the flat layout of firmware 2.0-2.3. Anything else is a one-line sylva::Error
// naming the missing field or the unsupported feature.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::ros {

enum class OusterProfile {
  Legacy,
  Rng19Rfl8Sig16Nir16,
  Rng19Rfl8Sig16Nir16Dual,
  Rng15Rfl8Nir8,
  Rng15Rfl8Nir8Dual,
  FusaRng15Rfl8Nir8Dual,
  FiveWordPixel,
  Rng15Rfl8Nir8Zone16,
  Rng19Rfl8Sig16Nir16Zone16,
  Rng15Rfl8Win8,
  Rng19Rfl8Sig16Zone16Dual,
  Rng19Rfl8Sig16Nir16Rgb16,
  Rng19Rfl8Sig16Nir16Rgb16Dual,
  Off,  // the sensor sends no lidar packets (IMU or zone monitoring only)
};

// The packet header layout ("Lidar Data Format", "Packet Header"): none in LEGACY.
enum class OusterHeader { Legacy, Standard, Fusa };
enum class OusterImuProfile { Legacy, Accel32Gyro32Nmea, Off };

struct OusterMetadata {
  std::string prod_line, firmware, lidar_mode;
  std::string layout = "nested";  // or "flat" (firmware 2.0-2.3 metadata)
  OusterProfile profile = OusterProfile::Legacy;
  std::string profile_name = "LEGACY";
  OusterHeader header = OusterHeader::Legacy;
  OusterImuProfile imu_profile = OusterImuProfile::Legacy;
  std::string imu_profile_name = "LEGACY";
  int imu_measurements_per_packet = 0;  // ACCEL32_GYRO32_NMEA only
  int columns_per_frame = 0, columns_per_packet = 16, pixels_per_column = 0;
  int fps = 0;                            // frames per second (lidar_mode "1024x10": 10), 0 if unknown
  int column_first = 0, column_last = 0;  // column_window, inclusive; first > last wraps past 0
  std::vector<double> beam_altitude_deg, beam_azimuth_deg;
  // Beam origin offset from the lidar origin (beam_to_lidar_transform, or the older
  // lidar_origin_to_beam_origin_mm as x), millimetres.
  double beam_offset_x_mm = 0.0, beam_offset_z_mm = 0.0;
  Eigen::Matrix4d lidar_to_sensor = Eigen::Matrix4d::Identity();  // translation in mm
  Eigen::Matrix4d imu_to_sensor = Eigen::Matrix4d::Identity();    // translation in mm
  int udp_port_lidar = 7502, udp_port_imu = 7503;                 // 0: not configured
  std::uint64_t serial = 0;                                       // prod_sn, 0 if absent
  std::uint32_t init_id = 0;                                      // initialization_id

  int returns() const;         // 2 for the dual-return profiles
  int window_columns() const;  // columns inside column_window
};

// Both the nested ("sensor_info", "lidar_data_format", ...) and the flat layouts.
OusterMetadata read_ouster_metadata(const std::string& path);
// The JSON beside a pcap: same stem; else the one whose stem is the longest prefix of the pcap's
// stem ("<meta>_<suffix>.pcap"), or that starts with it ("<pcap>_0.json", "<pcap>.1.json"); else
// the only .json there. Several candidates: the first (by name) whose ports and packet size the
// capture's packets match.
std::string find_ouster_metadata(const std::string& pcap_path);

struct OusterScan {
  std::uint32_t frame_id = 0;
  // Sensor frame, metres; time relative to stamp (first column); ring = beam; intensity =
  // reflectivity. Dual-return profiles: the second returns follow as extra points and the
  // extra field "return" says 1 or 2 (docs/DECISIONS.md, "Ouster second return").
  PointCloud cloud;
  int columns = 0;         // valid columns received
  int window_columns = 0;  // columns the sensor sends per frame (column_window)
  std::size_t pixels = 0;  // columns * beams, returns or not
  std::size_t second_returns = 0;
  bool partial() const { return columns < window_columns; }
};

struct OusterRecording {
  std::vector<OusterScan> scans;
  std::vector<ImuSample> imu;  // IMU frame, SI units, sensor clock
  std::size_t lidar_packets = 0, imu_packets = 0, other_packets = 0, bad_packets = 0;
  std::size_t other_sensor_packets = 0;  // lidar/IMU packets of another sensor in the capture
  std::size_t duplicate_columns = 0;     // a column received twice in one frame (kept once)
  int lidar_port = 0, imu_port = 0;      // the ports decoded (0: none)
  std::vector<std::string> notes;        // what the reader chose (a fallback port, ...)
};

// Decodes the lidar and IMU packets of one sensor. `sensor` picks it when the capture holds
// several: "" = the metadata's UDP ports (and serial number, when the packets carry one), a
// number up to 65535 = that lidar UDP port, a larger number = that serial number. When nothing
// arrives on the metadata's lidar port, the only stream of packets of the profile's size is
// taken (a note says so); several such streams are an error naming their ports.
// Points with no return (range 0) are dropped.
OusterRecording read_ouster_pcap(const std::string& pcap_path, const OusterMetadata& meta,
                                 const std::string& sensor = "");

}  // namespace sylva::ros
