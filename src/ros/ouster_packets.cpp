#include "ouster_packets.hpp"

#include <array>
#include <cmath>

#include "sylva/io/byte_reader.hpp"

namespace sylva::ros::ouster {
namespace {

using P = OusterProfile;
constexpr Bits kNone{};
constexpr Bits kRange19{0, 19}, kRange20{0, 20}, kRange15{0, 15, 3};  // 15-bit ranges: 8 mm units
constexpr Bits kRange19b{32, 19}, kRange15b{32, 15, 3};               // second return, word 1

// "Lidar Data Format", the "Data Block" table of each profile (user manual FW 2.2 to 3.2).
const std::array<ProfileInfo, 14> kProfiles{{
    {P::Legacy, "LEGACY", 12, kRange20, {32, 16}, kNone, kNone},
    {P::Rng19Rfl8Sig16Nir16, "RNG19_RFL8_SIG16_NIR16", 12, kRange19, {32, 8}, kNone, kNone},
    {P::Rng19Rfl8Sig16Nir16Dual, "RNG19_RFL8_SIG16_NIR16_DUAL", 16, kRange19, {24, 8}, kRange19b, {56, 8}},
    {P::Rng15Rfl8Nir8, "RNG15_RFL8_NIR8", 4, kRange15, {16, 8}, kNone, kNone},
    {P::Rng15Rfl8Nir8Dual, "RNG15_RFL8_NIR8_DUAL", 8, kRange15, {16, 8}, kRange15b, {48, 8}},
    {P::FusaRng15Rfl8Nir8Dual, "FUSA_RNG15_RFL8_NIR8_DUAL", 8, kRange15, {16, 8}, kRange15b, {48, 8}},
    {P::FiveWordPixel, "FIVE_WORD_PIXEL", 20, kRange19, {24, 8}, kRange19b, {56, 8}},
    {P::Rng15Rfl8Nir8Zone16, "RNG15_RFL8_NIR8_ZONE16", 8, kRange15, {16, 8}, kNone, kNone},
    {P::Rng19Rfl8Sig16Nir16Zone16, "RNG19_RFL8_SIG16_NIR16_ZONE16", 12, kRange19, {32, 8}, kNone, kNone},
    {P::Rng15Rfl8Win8, "RNG15_RFL8_WIN8", 4, kRange15, {16, 8}, kNone, kNone},
    {P::Rng19Rfl8Sig16Zone16Dual, "RNG19_RFL8_SIG16_ZONE16_DUAL", 16, kRange19, {24, 8}, kRange19b, {56, 8}},
    {P::Rng19Rfl8Sig16Nir16Rgb16, "RNG19_RFL8_SIG16_NIR16_RGB16", 16, kRange19, {24, 8}, kNone, kNone},
    {P::Rng19Rfl8Sig16Nir16Rgb16Dual, "RNG19_RFL8_SIG16_NIR16_RGB16_DUAL", 20, kRange19, {24, 8}, kRange19b, {56, 8}},
    {P::Off, "OFF", 0, kNone, kNone, kNone, kNone},
}};

// "Packet Header": standard (FW 2.2 on) and FuSa header bit positions.
struct HeaderBits {
  Bits frame_id, init_id, serial;
};
constexpr HeaderBits kStandardHeader{{16, 16}, {32, 24}, {56, 40}};
constexpr HeaderBits kFusaHeader{{32, 32}, {8, 24}, {88, 40}};

const HeaderBits& header_bits(OusterHeader h) { return h == OusterHeader::Fusa ? kFusaHeader : kStandardHeader; }

template <class T>
T load(const char* p) {
  return io::ByteReader::load<T>(p, io::Endian::Little);
}

}  // namespace

const ProfileInfo* find_profile(const std::string& name) {
  for (const ProfileInfo& p : kProfiles)
    if (name == p.name) return &p;
  return nullptr;
}

const ProfileInfo& profile_info(OusterProfile p) {
  for (const ProfileInfo& i : kProfiles)
    if (i.profile == p) return i;
  return kProfiles.front();
}

std::string profile_names() {
  std::string s;
  for (const ProfileInfo& p : kProfiles) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

std::uint64_t get_bits(const char* pixel, Bits f) {
  const int first = f.bit / 8, last = (f.bit + f.width - 1) / 8;
  std::uint64_t v = 0;
  for (int b = last; b >= first; --b) v = (v << 8) | std::uint8_t(pixel[b]);
  v >>= f.bit % 8;
  if (f.width < 64) v &= (std::uint64_t(1) << f.width) - 1;
  return v << f.upshift;
}

PacketLayout lidar_layout(const OusterMetadata& m) {
  PacketLayout L;
  L.header = m.header;
  L.pixel = std::size_t(profile_info(m.profile).pixel_bytes);
  L.columns = m.columns_per_packet;
  L.pixels = m.pixels_per_column;
  if (m.header != OusterHeader::Legacy) {  // "Packet Header" and "Packet Footer": 32 bytes each
    L.packet_header = L.packet_footer = 32;
    L.column_header = 12;
    L.column_footer = 0;
  }
  return L;
}

PacketHeader read_header(const PacketLayout& L, std::string_view packet) {
  PacketHeader h;
  if (L.header == OusterHeader::Legacy) {  // "Column Header" word 2 of the first column
    h.frame_id = load<std::uint16_t>(packet.data() + 10);
    return h;
  }
  const HeaderBits& b = header_bits(L.header);
  h.frame_id = std::uint32_t(get_bits(packet.data(), b.frame_id));
  h.init_id = std::uint32_t(get_bits(packet.data(), b.init_id));
  h.serial = get_bits(packet.data(), b.serial);
  return h;
}

ColumnHeader read_column(const PacketLayout& L, const char* column) {
  ColumnHeader c;
  c.timestamp = load<std::uint64_t>(column);
  c.measurement_id = load<std::uint16_t>(column + 8);
  // LEGACY: a 32-bit status after the column's pixels (0xffffffff valid); else bit 0 of word 3.
  const std::uint32_t status = L.header == OusterHeader::Legacy ? load<std::uint32_t>(column + L.column_size() - 4)
                                                                : load<std::uint16_t>(column + 10);
  c.valid = (status & 1u) != 0;
  return c;
}

std::uint64_t crc64(std::string_view bytes) {
  static const std::array<std::uint64_t, 256> table = [] {
    std::array<std::uint64_t, 256> t{};
    for (std::uint64_t i = 0; i < 256; ++i) {
      std::uint64_t r = i;
      for (int k = 0; k < 8; ++k) r = (r >> 1) ^ ((r & 1) ? 0xC96C5795D7870F42ULL : 0);  // ECMA-182, reflected
      t[i] = r;
    }
    return t;
  }();
  std::uint64_t crc = ~std::uint64_t(0);
  for (char c : bytes) crc = table[(crc ^ std::uint8_t(c)) & 0xff] ^ (crc >> 8);
  return ~crc;
}

std::optional<bool> crc_matches(const PacketLayout& L, std::string_view packet) {
  if (L.header != OusterHeader::Standard || packet.size() < L.packet_footer) return std::nullopt;
  const std::string_view footer = packet.substr(packet.size() - L.packet_footer);
  if (footer.find_first_not_of('\0') == std::string_view::npos) return std::nullopt;  // before FW 3.1
  return crc64(packet.substr(0, packet.size() - 8)) == load<std::uint64_t>(packet.data() + packet.size() - 8);
}

std::size_t imu_packet_size(const OusterMetadata& m) {
  switch (m.imu_profile) {
    case OusterImuProfile::Legacy: return 48;
    case OusterImuProfile::Accel32Gyro32Nmea: return 32 + 100 + 36 * std::size_t(m.imu_measurements_per_packet) + 32;
    case OusterImuProfile::Off: return 0;
  }
  return 0;
}

std::uint64_t imu_serial(const OusterMetadata& m, std::string_view packet) {
  if (m.imu_profile != OusterImuProfile::Accel32Gyro32Nmea || m.header == OusterHeader::Legacy) return 0;
  return get_bits(packet.data(), header_bits(m.header).serial);
}

namespace {
ImuSample imu_sample(const char* t, const char* acc, const char* gyro) {
  ImuSample s;
  s.t = double(load<std::uint64_t>(t)) * 1e-9;
  for (int k = 0; k < 3; ++k) {
    s.acc[k] = double(load<float>(acc + 4 * k)) * 9.80665;
    s.gyro[k] = double(load<float>(gyro + 4 * k)) * M_PI / 180.0;
  }
  return s;
}
}  // namespace

void read_imu(const OusterMetadata& m, std::string_view packet, std::vector<ImuSample>& out) {
  const char* p = packet.data();
  if (m.imu_profile == OusterImuProfile::Legacy) {  // sys, accel, gyro stamps; accel xyz (g), gyro xyz (deg/s)
    out.push_back(imu_sample(p + 16, p + 24, p + 36));
    return;
  }
  // ACCEL32_GYRO32_NMEA: after the header and the NMEA block, measurements of 36 bytes: stamp,
  // measurement id, status (bit 0 valid), accel xyz, gyro xyz (same units as LEGACY).
  for (int i = 0; i < m.imu_measurements_per_packet; ++i) {
    const char* q = p + 32 + 100 + 36 * std::size_t(i);
    if ((load<std::uint16_t>(q + 10) & 1u) != 0) out.push_back(imu_sample(q, q + 12, q + 24));
  }
}

}  // namespace sylva::ros::ouster
