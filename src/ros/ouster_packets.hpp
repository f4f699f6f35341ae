#pragma once
// Byte layout of Ouster lidar and IMU packets, internal to sylva_ros. Section names are the
// Ouster sensor user manual's ("Lidar Data Format", "IMU Data Format"); the bit positions agree
// with the Ouster SDK's profile table (ouster_client/src/types.cpp).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/ros/ouster.hpp"

namespace sylva::ros::ouster {

// A little-endian bit field of a pixel: `width` bits from bit `bit`, the value shifted left by
// `upshift` (the low-data-rate profiles send range in units of 8 mm).
struct Bits {
  int bit = 0, width = 0, upshift = 0;
  bool present() const { return width > 0; }
};

// "Lidar Data Format", "Data Block" of each profile: the channel data of one pixel.
struct ProfileInfo {
  OusterProfile profile;
  const char* name;
  int pixel_bytes;
  Bits range, reflectivity, range2, reflectivity2;  // range in mm; range2 absent if single return
};

const ProfileInfo* find_profile(const std::string& name);  // nullptr for a name not in the manual
const ProfileInfo& profile_info(OusterProfile p);
std::string profile_names();  // for error messages: "LEGACY, RNG19_RFL8_SIG16_NIR16, ..."

std::uint64_t get_bits(const char* pixel, Bits f);

struct PacketLayout {
  OusterHeader header = OusterHeader::Legacy;
  std::size_t packet_header = 0, column_header = 16, pixel = 12, column_footer = 4, packet_footer = 0;
  int columns = 16, pixels = 0;
  std::size_t column_size() const { return column_header + pixel * std::size_t(pixels) + column_footer; }
  std::size_t packet_size() const { return packet_header + column_size() * std::size_t(columns) + packet_footer; }
  std::size_t column(int c) const { return packet_header + std::size_t(c) * column_size(); }
};
PacketLayout lidar_layout(const OusterMetadata& m);

// "Packet Header" (standard or FuSa), or for LEGACY the first column's frame id.
struct PacketHeader {
  std::uint32_t frame_id = 0, init_id = 0;
  std::uint64_t serial = 0;  // 0 in LEGACY packets
};
PacketHeader read_header(const PacketLayout& L, std::string_view packet);

// "Column Header": timestamp (ns), measurement id, and the valid bit of the column status.
struct ColumnHeader {
  std::uint64_t timestamp = 0;
  int measurement_id = 0;
  bool valid = false;
};
ColumnHeader read_column(const PacketLayout& L, const char* column);

// "Packet Footer" of standard-header packets, firmware 3.1 on: CRC-64 (ECMA-182, as CRC-64/XZ)
// of the packet before its last 8 bytes. nullopt when the packet cannot carry one (LEGACY, FuSa,
// an all-zero footer); else whether it matches (firmware 2.x footers hold a constant: false).
std::optional<bool> crc_matches(const PacketLayout& L, std::string_view packet);
std::uint64_t crc64(std::string_view bytes);

// "IMU Data Format": LEGACY (48 bytes, one sample) or ACCEL32_GYRO32_NMEA (packet header, NMEA
// block, imu_measurements_per_packet measurements). 0 when the profile sends none.
std::size_t imu_packet_size(const OusterMetadata& m);
// The serial number an ACCEL32_GYRO32_NMEA packet carries (0 for LEGACY IMU packets).
std::uint64_t imu_serial(const OusterMetadata& m, std::string_view packet);
// Appends the packet's valid samples (g -> m/s^2, deg/s -> rad/s; time: the gyro's stamp).
void read_imu(const OusterMetadata& m, std::string_view packet, std::vector<ImuSample>& out);

// Zone monitoring packets (firmware 3.2): recognised by size and counted, not decoded.
constexpr std::size_t kZonePacketSize = 32 + 8 + 32 + 16 * 36 + 32;

}  // namespace sylva::ros::ouster
