#pragma once
// The Ouster tests' packet writer, written from the Ouster sensor user manual's tables ("Lidar
// Data Format", "IMU Data Format") apart from the decoder's: a round trip through it checks the
// decoder against the manual, not against itself.
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace ouster_test {

// A pixel field as the manual draws it: bits [lo, lo + bits) of the pixel, value in `unit_mm`.
struct Field {
  int lo = 0, bits = 0, unit_mm = 1;
};

struct ProfileSpec {
  std::string name;
  int pixel_bytes;
  Field range, reflectivity, range2, reflectivity2;  // bits 0: single return
};
const std::vector<ProfileSpec>& profile_specs();  // every lidar profile of the manual
inline void PrintTo(const ProfileSpec& p, std::ostream* os) { *os << p.name; }

// What the test sensor's metadata says.
struct Sensor {
  std::string profile = "RNG19_RFL8_SIG16_NIR16", header_type;  // header_type "" = by profile
  int columns = 64, beams = 4, columns_per_packet = 16, window_first = 0, window_last = -1;  // -1: columns - 1
  std::uint64_t serial = 122246000293;
  std::uint32_t init_id = 390076;
  int lidar_port = 7502, imu_port = 7503;
  std::string imu_profile = "LEGACY";
  int imu_per_packet = 0;
  std::vector<double> altitude = {0.0, 30.0, -30.0, 89.0}, azimuth = {3.0, -1.5, 0.0, 0.0};
  double beam_x_mm = 15.806, beam_z_mm = 4.0;
  bool flat = false;  // the firmware 2.0-2.3 layout
  bool fusa() const;
};
std::string metadata_json(const Sensor& s);

struct Pixel {
  std::uint32_t range_mm = 0, reflectivity = 0, range2_mm = 0, reflectivity2 = 0;
};
struct Column {
  std::uint64_t ns = 0;
  int measurement_id = 0;
  bool valid = true;
  std::vector<Pixel> pixels;  // one per beam
};
// Columns beyond those given are written invalid. Other bits of each pixel are ones, so a decoder
// that does not mask its fields fails.
std::string lidar_packet(const Sensor& s, std::uint32_t frame_id, const std::vector<Column>& cols, bool crc = false);
// A packet of `columns_per_packet` consecutive valid columns from `first` with range_mm(beam, column).
std::string lidar_packet_run(const Sensor& s, std::uint32_t frame_id, int first, std::uint64_t t0_ns);

std::string legacy_imu_packet(std::uint64_t ns, const Eigen::Vector3d& acc_g, const Eigen::Vector3d& gyro_dps);
struct ImuMeasurement {
  std::uint64_t ns = 0;
  bool valid = true;
  Eigen::Vector3d acc_g = Eigen::Vector3d::Zero(), gyro_dps = Eigen::Vector3d::Zero();
};
std::string nmea_imu_packet(const Sensor& s, const std::vector<ImuMeasurement>& ms);

struct Datagram {
  std::string payload;
  int port = 7502;
  std::uint32_t src_ip = 0xA9FE0002;  // 169.254.0.2
};
std::string pcap_file(const std::vector<Datagram>& datagrams);

// The manual's "Lidar Range Data To Sensor XYZ Coordinate Frame", metres.
Eigen::Vector3d expected_point(const Sensor& s, int beam, int measurement_id, double range_mm);
// The range a sensor-frame point was measured at (the inverse of expected_point), mm.
double range_of(const Sensor& s, const Eigen::Vector3d& p_sensor_m, int measurement_id);
std::uint64_t crc64_xz(std::string_view bytes);  // bit by bit, independent of the decoder's table

}  // namespace ouster_test
