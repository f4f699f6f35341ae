// Ouster sensor metadata JSON -> OusterMetadata. Two layouts: the nested one of firmware 2.4 on
// and the SDK since 0.9 ("sensor_info", "lidar_data_format", "config_params", "beam_intrinsics",
// "lidar_intrinsics", "imu_intrinsics", "imu_data_format"), and the flat one of firmware 2.0-2.3
// (fields at the top level, the data format under "data_format"). Defaults are the SDK's where a
// field may be absent (ouster_client/src/metadata.cpp); a field that must be there is named in a
// one-line sylva::Error, never a JSON library message.
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>

#include "ouster_packets.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/ros/ouster.hpp"

namespace sylva::ros {
namespace {
using nlohmann::json;

enum class Sec { SensorInfo, Format, Config, Beams, Lidar, Imu, ImuFormat };

const char* nested_name(Sec s) {
  switch (s) {
    case Sec::SensorInfo: return "sensor_info";
    case Sec::Format: return "lidar_data_format";
    case Sec::Config: return "config_params";
    case Sec::Beams: return "beam_intrinsics";
    case Sec::Lidar: return "lidar_intrinsics";
    case Sec::Imu: return "imu_intrinsics";
    case Sec::ImuFormat: return "imu_data_format";
  }
  return "";
}

// Typed look-ups in either layout; every failure is a sylva::Error naming the field.
class Fields {
 public:
  Fields(const json& root, std::string path) : root_(root), path_(std::move(path)) {
    for (Sec s : {Sec::SensorInfo, Sec::Format, Sec::Config, Sec::Beams, Sec::Lidar, Sec::Imu})
      if (root_.contains(nested_name(s))) nested_ = true;
  }
  bool nested() const { return nested_; }

  [[noreturn]] void fail(const std::string& what) const { throw Error("Ouster metadata: " + what, path_); }

  // "lidar_data_format.columns_per_frame", or its flat-layout name.
  std::string name(Sec s, const char* key) const {
    if (nested_) return std::string(nested_name(s)) + "." + key;
    return s == Sec::Format ? std::string("data_format.") + key : std::string(key);
  }

  // The field in its nested section, else where the flat layout keeps it (files that mix both).
  const json* find(Sec s, const char* key) const {
    if (nested_)
      if (const json* v = member(section(nested_name(s)), key)) return v;
    return member(s == Sec::Format ? section("data_format") : s == Sec::ImuFormat ? section("imu_data_format") : &root_, key);
  }

  std::optional<long long> integer(Sec s, const char* key) const {
    const json* v = find(s, key);
    if (!v) return std::nullopt;
    if (v->is_string()) {  // prod_sn and some counters are written as strings
      const std::string t = v->get<std::string>();
      if (!t.empty() && t.size() < 19 && t.find_first_not_of("0123456789") == std::string::npos) return std::stoll(t);
    } else if (v->is_number()) {
      const double d = v->get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) return static_cast<long long>(d);
    }
    fail(name(s, key) + " is not an integer");
  }

  int integer_in(Sec s, const char* key, int lo, int hi, int fallback) const {
    const auto v = integer(s, key);
    if (!v) return fallback;
    if (*v < lo || *v > hi) fail(name(s, key) + " = " + std::to_string(*v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return int(*v);
  }

  std::optional<double> number(Sec s, const char* key) const {
    const json* v = find(s, key);
    if (!v) return std::nullopt;
    if (!v->is_number()) fail(name(s, key) + " is not a number");
    return v->get<double>();
  }

  std::string text(Sec s, const char* key, const std::string& fallback = "") const {
    const json* v = find(s, key);
    if (!v) return fallback;
    if (!v->is_string()) fail(name(s, key) + " is not a string");
    return v->get<std::string>();
  }

  std::optional<std::vector<double>> numbers(Sec s, const char* key) const {
    const json* v = find(s, key);
    if (!v) return std::nullopt;
    if (!v->is_array()) fail(name(s, key) + " is not an array of numbers");
    std::vector<double> out;
    for (const json& e : *v) {
      if (e.is_array()) fail(name(s, key) + ": per-pixel beam angles (arrays of arrays) are not supported");
      if (!e.is_number()) fail(name(s, key) + " is not an array of numbers");
      out.push_back(e.get<double>());
    }
    return out;
  }

  Eigen::Matrix4d matrix(Sec s, const char* key, const Eigen::Matrix4d& fallback) const {
    const auto v = numbers(s, key);
    if (!v) return fallback;
    if (v->size() != 16) fail(name(s, key) + " must be 16 numbers (row-major 4x4)");
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = (*v)[std::size_t(k)];
    return m;
  }

 private:
  static const json* member(const json* sec, const char* key) {
    if (!sec) return nullptr;
    const auto it = sec->find(key);
    if (it == sec->end() || it->is_null() || (it->is_string() && it->get_ref<const std::string&>().empty())) return nullptr;
    return &*it;  // null and "" are absent
  }

  const json* section(const char* key) const {
    const auto it = root_.find(key);
    if (it == root_.end() || it->is_null()) return nullptr;
    if (!it->is_object()) fail(std::string(key) + " is not an object");
    return &*it;
  }

  const json& root_;
  std::string path_;
  bool nested_ = false;
};

// SDK defaults (ouster_client/src/metadata.cpp) for metadata that omits them.
Eigen::Matrix4d default_lidar_to_sensor() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = m(1, 1) = -1.0;
  m(2, 3) = 36.18;
  return m;
}

Eigen::Matrix4d default_imu_to_sensor() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 3) = Eigen::Vector3d(6.253, -11.775, 7.645);
  return m;
}

double default_beam_offset_mm(const std::string& prod_line) {
  if (prod_line.rfind("OS-0-", 0) == 0) return 27.67;
  if (prod_line.rfind("OS-1-", 0) == 0) return 15.806;
  if (prod_line.rfind("OS-2-", 0) == 0) return 13.762;
  return 12.163;  // gen 1
}

// lidar_mode "1024x10": part 0 is 1024 columns, part 1 is 10 frames per second; 0 if not of that form.
int mode_part(const std::string& mode, int part) {
  const auto x = mode.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == mode.size() || x > 5 || mode.size() - x > 4 ||
      mode.find_first_not_of("0123456789") != x || mode.find_first_not_of("0123456789", x + 1) != std::string::npos)
    return 0;
  return std::stoi(part == 0 ? mode.substr(0, x) : mode.substr(x + 1));
}

// prod_sn as a string or a number; 0 (unknown: packets are not filtered by it) otherwise.
std::uint64_t serial_of(const json* sn) {
  if (sn && sn->is_number_unsigned()) return sn->get<std::uint64_t>();
  if (!sn || !sn->is_string()) return 0;
  const std::string t = sn->get<std::string>();
  if (t.empty() || t.size() > 19 || t.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stoull(t);
}

void read_identity(const Fields& f, OusterMetadata& m) {
  m.layout = f.nested() ? "nested" : "flat";
  m.prod_line = f.text(Sec::SensorInfo, "prod_line");
  m.firmware = f.text(Sec::SensorInfo, "build_rev", f.text(Sec::SensorInfo, "image_rev"));
  m.lidar_mode = f.text(Sec::Config, "lidar_mode");
  m.serial = serial_of(f.find(Sec::SensorInfo, "prod_sn"));
  m.init_id = std::uint32_t(f.integer(Sec::SensorInfo, "initialization_id").value_or(0) & 0xffffff);  // 24 bits in packets
  m.udp_port_lidar = f.integer_in(Sec::Config, "udp_port_lidar", 0, 65535, 7502);
  m.udp_port_imu = f.integer_in(Sec::Config, "udp_port_imu", 0, 65535, 7503);
}

// The lidar profile and packet header ("Lidar Data Format"), the IMU profile ("IMU Data Format").
void read_profiles(const Fields& f, OusterMetadata& m) {
  m.profile_name = f.text(Sec::Format, "udp_profile_lidar", f.text(Sec::Config, "udp_profile_lidar", "LEGACY"));
  const ouster::ProfileInfo* p = ouster::find_profile(m.profile_name);
  if (!p) f.fail("lidar profile " + m.profile_name + " is not supported (known: " + ouster::profile_names() + ")");
  m.profile = p->profile;
  const std::string header = f.text(Sec::Format, "header_type");
  if (m.profile == OusterProfile::Legacy) m.header = OusterHeader::Legacy;
  else if (header == "FUSA" || (header.empty() && m.profile == OusterProfile::FusaRng15Rfl8Nir8Dual)) m.header = OusterHeader::Fusa;
  else if (header.empty() || header == "STANDARD") m.header = OusterHeader::Standard;
  else f.fail("packet header_type " + header + " is not supported (STANDARD, FUSA)");

  m.imu_profile_name = f.text(Sec::Format, "udp_profile_imu", f.text(Sec::Config, "udp_profile_imu", "LEGACY"));
  if (m.imu_profile_name == "LEGACY") m.imu_profile = OusterImuProfile::Legacy;
  else if (m.imu_profile_name == "ACCEL32_GYRO32_NMEA") m.imu_profile = OusterImuProfile::Accel32Gyro32Nmea;
  else if (m.imu_profile_name == "OFF") m.imu_profile = OusterImuProfile::Off;
  else f.fail("IMU profile " + m.imu_profile_name + " is not supported (LEGACY, ACCEL32_GYRO32_NMEA, OFF)");
  if (m.imu_profile == OusterImuProfile::Accel32Gyro32Nmea) {
    if (m.header == OusterHeader::Legacy) f.fail("LEGACY lidar packets with ACCEL32_GYRO32_NMEA IMU packets is not a sensor configuration");
    m.imu_measurements_per_packet = f.integer_in(Sec::ImuFormat, "imu_measurements_per_packet", 1, 1000, 0);
    if (m.imu_measurements_per_packet == 0)
      f.fail("lacks " + f.name(Sec::ImuFormat, "imu_measurements_per_packet") + " (needed by the ACCEL32_GYRO32_NMEA IMU profile)");
  }
}

// Frame size, packet size and column window ("Lidar Data Format", "Azimuth Window").
void read_format(const Fields& f, OusterMetadata& m) {
  const int from_mode = mode_part(m.lidar_mode, 0);
  m.fps = f.integer_in(Sec::Format, "fps", 0, 1000, mode_part(m.lidar_mode, 1));
  m.columns_per_frame = f.integer_in(Sec::Format, "columns_per_frame", 1, 65535, from_mode);
  if (m.columns_per_frame == 0)
    f.fail("lacks " + f.name(Sec::Format, "columns_per_frame") + " and " + f.name(Sec::Config, "lidar_mode"));
  const int cpp_config = f.integer_in(Sec::Config, "columns_per_packet", 1, 65535, 16);
  m.columns_per_packet = f.integer_in(Sec::Format, "columns_per_packet", 1, 65535, cpp_config);
  m.pixels_per_column = f.integer_in(Sec::Format, "pixels_per_column", 1, 65535, 0);  // 0: the beam count
  m.column_first = 0;
  m.column_last = m.columns_per_frame - 1;
  if (const auto w = f.numbers(Sec::Format, "column_window")) {
    if (w->size() != 2) f.fail(f.name(Sec::Format, "column_window") + " must be two column indices");
    for (double c : *w)
      if (c < 0 || c >= m.columns_per_frame || c != std::floor(c))
        f.fail(f.name(Sec::Format, "column_window") + " holds a column outside 0.." + std::to_string(m.columns_per_frame - 1));
    m.column_first = int((*w)[0]);
    m.column_last = int((*w)[1]);
  }
}

// Beam angles and origins, extrinsics ("Sensor Intrinsic Calibration").
void read_geometry(const Fields& f, OusterMetadata& m) {
  const auto alt = f.numbers(Sec::Beams, "beam_altitude_angles");
  const auto azi = f.numbers(Sec::Beams, "beam_azimuth_angles");
  if (!alt) f.fail("lacks " + f.name(Sec::Beams, "beam_altitude_angles"));
  if (!azi) f.fail("lacks " + f.name(Sec::Beams, "beam_azimuth_angles"));
  m.beam_altitude_deg = *alt;
  m.beam_azimuth_deg = *azi;
  if (m.pixels_per_column == 0) m.pixels_per_column = int(alt->size());
  if (int(alt->size()) != m.pixels_per_column || int(azi->size()) != m.pixels_per_column)
    f.fail(std::to_string(alt->size()) + " altitude and " + std::to_string(azi->size()) + " azimuth beam angles for " +
           std::to_string(m.pixels_per_column) + " pixels per column");
  Eigen::Matrix4d beam = Eigen::Matrix4d::Identity();
  beam(0, 3) = f.number(Sec::Beams, "lidar_origin_to_beam_origin_mm").value_or(default_beam_offset_mm(m.prod_line));
  beam = f.matrix(Sec::Beams, "beam_to_lidar_transform", beam);
  m.beam_offset_x_mm = beam(0, 3);
  m.beam_offset_z_mm = beam(2, 3);
  m.lidar_to_sensor = f.matrix(Sec::Lidar, "lidar_to_sensor_transform", default_lidar_to_sensor());
  m.imu_to_sensor = f.matrix(Sec::Imu, "imu_to_sensor_transform", default_imu_to_sensor());
}

void check_packet_size(const Fields& f, const OusterMetadata& m) {
  if (m.columns_per_packet > m.columns_per_frame) f.fail("columns_per_packet exceeds columns_per_frame");
  const std::size_t bytes = ouster::lidar_layout(m).packet_size();
  if (m.profile != OusterProfile::Off && bytes > 65507)
    f.fail("a lidar packet of " + std::to_string(bytes) + " bytes does not fit a UDP datagram");
}

json parse_json(const std::string& path) {
  const std::string text = read_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error("Ouster metadata is not valid JSON (error at byte " + std::to_string(e.byte) + ")", path);
  } catch (const json::exception&) {
    throw Error("Ouster metadata is not valid JSON", path);
  }
  if (!j.is_object()) throw Error("Ouster metadata is not a JSON object", path);
  return j;
}

}  // namespace

int OusterMetadata::returns() const { return ouster::profile_info(profile).range2.present() ? 2 : 1; }

int OusterMetadata::window_columns() const {
  return column_first <= column_last ? column_last - column_first + 1 : columns_per_frame - column_first + column_last + 1;
}

OusterMetadata read_ouster_metadata(const std::string& path) {
  const json root = parse_json(path);
  const Fields f(root, path);
  OusterMetadata m;
  try {
    read_identity(f, m);
    read_profiles(f, m);
    read_format(f, m);
    read_geometry(f, m);
  } catch (const json::exception&) {  // a look-up above missed a type check: still one clear line
    f.fail("a field has an unexpected type");
  }
  check_packet_size(f, m);
  return m;
}

}  // namespace sylva::ros
