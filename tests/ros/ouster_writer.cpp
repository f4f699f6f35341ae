#include "ouster_writer.hpp"

#include <cmath>
#include <cstring>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace ouster_test {
namespace {

void put(std::string& b, std::size_t at, std::uint64_t v, int bytes) {  // little endian
  for (int k = 0; k < bytes; ++k) b[at + std::size_t(k)] = char((v >> (8 * k)) & 0xff);
}

void put_be(std::string& b, std::size_t at, std::uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) b[at + std::size_t(k)] = char((v >> (8 * (bytes - 1 - k))) & 0xff);
}

void put_float(std::string& b, std::size_t at, double v) {
  const float f = float(v);
  std::memcpy(b.data() + at, &f, 4);
}

// Writes `value` into bits [lo, lo + bits) of the pixel at p (bit 0 = lowest bit of byte 0).
void set_field(char* p, Field f, std::uint64_t value) {
  value /= std::uint64_t(f.unit_mm);
  for (int k = 0; k < f.bits; ++k) {
    const int bit = f.lo + k;
    const char mask = char(1 << (bit % 8));
    p[bit / 8] = char((value >> k) & 1 ? p[bit / 8] | mask : p[bit / 8] & ~mask);
  }
}

const Eigen::Matrix4d& lidar_to_sensor() {  // the SDK's default: rotated 180 deg about z, 36.18 mm up
  static const Eigen::Matrix4d m = [] {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t(0, 0) = t(1, 1) = -1.0;
    t(2, 3) = 36.18;
    return t;
  }();
  return m;
}

std::vector<double> row_major(const Eigen::Matrix4d& m) {
  std::vector<double> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.push_back(m(r, c));
  return v;
}

std::string header(const Sensor& s, std::uint32_t frame_id, int packet_type) {
  std::string h(32, '\0');
  if (s.fusa()) {  // FuSa: type u8, init id 24 bits, frame id u32, alert flags, serial 40 bits at byte 11
    put(h, 0, std::uint64_t(packet_type), 1);
    put(h, 1, s.init_id, 3);
    put(h, 4, frame_id, 4);
    put(h, 11, s.serial, 5);
  } else {  // standard: type u16, frame id u16, init id 24 bits, serial 40 bits at byte 7
    put(h, 0, std::uint64_t(packet_type), 2);
    put(h, 2, frame_id, 2);
    put(h, 4, s.init_id, 3);
    put(h, 7, s.serial, 5);
  }
  return h;
}

}  // namespace

// "Lidar Data Format", "Data Block" of each profile: word w, bits [hi:lo] as the manual draws them.
const std::vector<ProfileSpec>& profile_specs() {
  static const Field r19{0, 19}, r15{0, 15, 8}, r19_2{32, 19}, r15_2{32, 15, 8};
  static const std::vector<ProfileSpec> specs = {
      {"LEGACY", 12, {0, 20}, {32, 16}, {}, {}},
      {"RNG19_RFL8_SIG16_NIR16", 12, r19, {32, 8}, {}, {}},
      {"RNG19_RFL8_SIG16_NIR16_DUAL", 16, r19, {24, 8}, r19_2, {56, 8}},
      {"RNG15_RFL8_NIR8", 4, r15, {16, 8}, {}, {}},
      {"RNG15_RFL8_NIR8_DUAL", 8, r15, {16, 8}, r15_2, {48, 8}},
      {"FUSA_RNG15_RFL8_NIR8_DUAL", 8, r15, {16, 8}, r15_2, {48, 8}},
      {"FIVE_WORD_PIXEL", 20, r19, {24, 8}, r19_2, {56, 8}},
      {"RNG15_RFL8_NIR8_ZONE16", 8, r15, {16, 8}, {}, {}},
      {"RNG19_RFL8_SIG16_NIR16_ZONE16", 12, r19, {32, 8}, {}, {}},
      {"RNG15_RFL8_WIN8", 4, r15, {16, 8}, {}, {}},
      {"RNG19_RFL8_SIG16_ZONE16_DUAL", 16, r19, {24, 8}, r19_2, {56, 8}},
      {"RNG19_RFL8_SIG16_NIR16_RGB16", 16, r19, {24, 8}, {}, {}},
      {"RNG19_RFL8_SIG16_NIR16_RGB16_DUAL", 20, r19, {24, 8}, r19_2, {56, 8}},
  };
  return specs;
}

namespace {
const ProfileSpec& spec_of(const std::string& name) {
  for (const ProfileSpec& p : profile_specs())
    if (p.name == name) return p;
  throw std::runtime_error("test writer: no profile " + name);
}
}  // namespace

bool Sensor::fusa() const { return header_type == "FUSA" || (header_type.empty() && profile.rfind("FUSA_", 0) == 0); }

std::string metadata_json(const Sensor& s) {
  using nlohmann::json;
  Eigen::Matrix4d beam = Eigen::Matrix4d::Identity();
  beam(0, 3) = s.beam_x_mm;
  beam(2, 3) = s.beam_z_mm;
  Eigen::Matrix4d imu = Eigen::Matrix4d::Identity();
  imu.block<3, 1>(0, 3) = Eigen::Vector3d(6.253, -11.775, 7.645);
  const int last = s.window_last < 0 ? s.columns - 1 : s.window_last;
  json format = {{"columns_per_frame", s.columns}, {"columns_per_packet", s.columns_per_packet},
                 {"pixels_per_column", s.beams}, {"column_window", {s.window_first, last}},
                 {"udp_profile_lidar", s.profile}, {"udp_profile_imu", s.imu_profile}, {"fps", 10}};
  if (!s.header_type.empty()) format["header_type"] = s.header_type;
  const json info = {{"prod_line", "OS-1-" + std::to_string(s.beams)}, {"build_rev", "v3.1.0"},
                     {"prod_sn", std::to_string(s.serial)}, {"initialization_id", s.init_id}};
  const json config = {{"lidar_mode", std::to_string(s.columns) + "x10"}, {"udp_port_lidar", s.lidar_port},
                       {"udp_port_imu", s.imu_port}};
  const json beams = {{"beam_altitude_angles", s.altitude}, {"beam_azimuth_angles", s.azimuth},
                      {"beam_to_lidar_transform", row_major(beam)}};
  if (s.flat) {  // firmware 2.0-2.3: everything at the top level, the format under data_format
    json j = info;
    j.update(config);
    j.update(beams);
    j["data_format"] = format;
    j["lidar_to_sensor_transform"] = row_major(lidar_to_sensor());
    j["imu_to_sensor_transform"] = row_major(imu);
    return j.dump();
  }
  json j = {{"sensor_info", info}, {"lidar_data_format", format}, {"config_params", config}, {"beam_intrinsics", beams},
            {"lidar_intrinsics", {{"lidar_to_sensor_transform", row_major(lidar_to_sensor())}}},
            {"imu_intrinsics", {{"imu_to_sensor_transform", row_major(imu)}}}};
  if (s.imu_per_packet) j["imu_data_format"] = {{"imu_measurements_per_packet", s.imu_per_packet}};
  return j.dump();
}

std::string lidar_packet(const Sensor& s, std::uint32_t frame_id, const std::vector<Column>& cols, bool crc) {
  const ProfileSpec& p = spec_of(s.profile);
  const bool legacy = p.name == "LEGACY";
  const std::size_t col_header = legacy ? 16 : 12, col_footer = legacy ? 4 : 0;
  const std::size_t col_size = col_header + std::size_t(p.pixel_bytes * s.beams) + col_footer;
  std::string out = legacy ? std::string() : header(s, frame_id, 1);
  for (int c = 0; c < s.columns_per_packet; ++c) {
    std::string col(col_size, '\xff');
    const Column blank;
    const Column& k = std::size_t(c) < cols.size() ? cols[std::size_t(c)] : blank;
    put(col, 0, k.ns, 8);
    put(col, 8, std::uint64_t(k.measurement_id), 2);
    if (legacy) {
      put(col, 10, frame_id, 2);
      put(col, 12, 0, 4);  // encoder count
      put(col, col_size - 4, k.valid && !k.pixels.empty() ? 0xffffffffu : 0u, 4);
    } else {
      put(col, 10, k.valid && !k.pixels.empty() ? 1 : 0, 2);
    }
    for (std::size_t i = 0; i < k.pixels.size(); ++i) {
      char* px = col.data() + col_header + i * std::size_t(p.pixel_bytes);
      set_field(px, p.range, k.pixels[i].range_mm);
      set_field(px, p.reflectivity, k.pixels[i].reflectivity);
      if (p.range2.bits) {
        set_field(px, p.range2, k.pixels[i].range2_mm);
        set_field(px, p.reflectivity2, k.pixels[i].reflectivity2);
      }
    }
    out += col;
  }
  if (!legacy) {
    std::string footer(32, '\0');
    out += footer;
    if (crc) put(out, out.size() - 8, crc64_xz(std::string_view(out).substr(0, out.size() - 8)), 8);
  }
  return out;
}

std::string lidar_packet_run(const Sensor& s, std::uint32_t frame_id, int first, std::uint64_t t0_ns) {
  std::vector<Column> cols;
  for (int c = 0; c < s.columns_per_packet; ++c) {
    Column k{t0_ns + std::uint64_t(first + c) * 1000000ULL, first + c, true, {}};
    for (int i = 0; i < s.beams; ++i) k.pixels.push_back({std::uint32_t(8000 + 800 * i), std::uint32_t(10 + i), 0, 0});
    cols.push_back(k);
  }
  return lidar_packet(s, frame_id, cols);
}

std::string legacy_imu_packet(std::uint64_t ns, const Eigen::Vector3d& acc_g, const Eigen::Vector3d& gyro_dps) {
  std::string b(48, '\0');
  put(b, 0, 1, 8);  // the host's system stamp: another clock
  put(b, 8, ns - 500, 8);
  put(b, 16, ns, 8);
  for (int k = 0; k < 3; ++k) {
    put_float(b, 24 + 4 * std::size_t(k), acc_g[k]);
    put_float(b, 36 + 4 * std::size_t(k), gyro_dps[k]);
  }
  return b;
}

std::string nmea_imu_packet(const Sensor& s, const std::vector<ImuMeasurement>& ms) {
  std::string b = header(s, 0, 2) + std::string(100, '\0');
  const std::string sentence = "$GPRMC,,V,,,,,,,,,,N*53";
  b.replace(32 + 8, sentence.size(), sentence);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    std::string m(36, '\0');
    put(m, 0, ms[i].ns, 8);
    put(m, 8, i, 2);
    put(m, 10, ms[i].valid ? 1 : 0, 2);
    for (int k = 0; k < 3; ++k) {
      put_float(m, 12 + 4 * std::size_t(k), ms[i].acc_g[k]);
      put_float(m, 24 + 4 * std::size_t(k), ms[i].gyro_dps[k]);
    }
    b += m;
  }
  return b + std::string(32, '\0');
}

std::string pcap_file(const std::vector<Datagram>& datagrams) {
  std::string out(24, '\0');
  put(out, 0, 0xa1b2c3d4, 4);
  put(out, 4, 2, 2);
  put(out, 6, 4, 2);
  put(out, 16, 65535, 4);
  put(out, 20, 1, 4);  // Ethernet
  std::uint32_t t = 1000;
  for (const Datagram& d : datagrams) {
    std::string f(14 + 20 + 8, '\0');
    put_be(f, 12, 0x0800, 2);
    f[14] = 0x45;
    put_be(f, 16, 20 + 8 + d.payload.size(), 2);
    f[23] = 17;  // UDP
    put_be(f, 26, d.src_ip, 4);
    put_be(f, 30, 0xA9FE0001, 4);
    put_be(f, 34, 7502, 2);
    put_be(f, 36, std::uint64_t(d.port), 2);
    put_be(f, 38, 8 + d.payload.size(), 2);
    f += d.payload;
    std::string rec(16, '\0');
    put(rec, 0, t++, 4);
    put(rec, 8, f.size(), 4);
    put(rec, 12, f.size(), 4);
    out += rec + f;
  }
  return out;
}

Eigen::Vector3d expected_point(const Sensor& s, int beam, int measurement_id, double range_mm) {
  const double enc = 2.0 * M_PI * (1.0 - double(measurement_id) / s.columns);
  const double azi = enc - s.azimuth[std::size_t(beam)] * M_PI / 180.0, alt = s.altitude[std::size_t(beam)] * M_PI / 180.0;
  const double n = std::hypot(s.beam_x_mm, s.beam_z_mm);
  const Eigen::Vector3d dir(std::cos(azi) * std::cos(alt), std::sin(azi) * std::cos(alt), std::sin(alt));
  const Eigen::Vector3d origin(s.beam_x_mm * std::cos(enc), s.beam_x_mm * std::sin(enc), s.beam_z_mm);
  const Eigen::Vector3d lidar = (range_mm - n) * dir + origin;
  return (lidar_to_sensor().block<3, 3>(0, 0) * lidar + lidar_to_sensor().block<3, 1>(0, 3)) / 1000.0;
}

double range_of(const Sensor& s, const Eigen::Vector3d& p_sensor_m, int measurement_id) {
  const Eigen::Vector3d lidar = lidar_to_sensor().block<3, 3>(0, 0).transpose() *
                                (p_sensor_m * 1000.0 - lidar_to_sensor().block<3, 1>(0, 3));
  const double enc = 2.0 * M_PI * (1.0 - double(measurement_id) / s.columns);
  const Eigen::Vector3d origin(s.beam_x_mm * std::cos(enc), s.beam_x_mm * std::sin(enc), s.beam_z_mm);
  return std::hypot(s.beam_x_mm, s.beam_z_mm) + (lidar - origin).norm();
}

std::uint64_t crc64_xz(std::string_view bytes) {
  std::uint64_t crc = ~0ULL;
  for (char ch : bytes) {
    crc ^= std::uint8_t(ch);
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? (crc >> 1) ^ 0xC96C5795D7870F42ULL : crc >> 1;
  }
  return ~crc;
}

}  // namespace ouster_test
