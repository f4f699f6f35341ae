#include "sylva/ros/ouster.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/ros/pcap.hpp"

namespace sylva::ros {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Eigen::Matrix4d matrix4(const json& j, const std::string& what, const std::string& path) {
  if (!j.is_array() || j.size() != 16) throw Error(what + " must be 16 numbers", path);
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = j[k].get<double>();  // row-major
  return m;
}

// Byte layout of one lidar packet (Ouster software user manual, "Lidar Data Format").
struct Layout {
  std::size_t packet_header, column_header, pixel, column_footer, packet_footer;
  std::size_t column(int pixels) const { return column_header + pixel * std::size_t(pixels) + column_footer; }
  std::size_t packet(int pixels, int columns) const { return packet_header + column(pixels) * columns + packet_footer; }
};

Layout layout_of(OusterProfile p) {
  switch (p) {
    case OusterProfile::Legacy: return {0, 16, 12, 4, 0};
    case OusterProfile::Rng19Rfl8Sig16Nir16: return {32, 12, 12, 0, 32};
    case OusterProfile::Rng15Rfl8Nir8: return {32, 12, 4, 0, 32};
  }
  return {0, 16, 12, 4, 0};
}

struct ScanBuilder {
  OusterScan scan;
  std::uint64_t t0 = 0;
  std::vector<std::uint64_t> abs_ns;  // per point, made relative when the scan closes
};

}  // namespace

OusterMetadata read_ouster_metadata(const std::string& path) {
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw Error(std::string("bad Ouster metadata JSON: ") + e.what(), path);
  }
  try {
    // Newer SDKs nest everything; firmware 2.x writes it flat.
    const json& info = j.contains("sensor_info") ? j["sensor_info"] : j;
    const json& beams = j.contains("beam_intrinsics") ? j["beam_intrinsics"] : j;
    const json& lidar = j.contains("lidar_intrinsics") ? j["lidar_intrinsics"] : j;
    const json& imu = j.contains("imu_intrinsics") ? j["imu_intrinsics"] : j;
    const json& cfg = j.contains("config_params") ? j["config_params"] : j;
    const json& fmt = j.at("data_format");
    OusterMetadata m;
    m.prod_line = info.value("prod_line", "");
    m.firmware = info.value("build_rev", "");
    m.lidar_mode = cfg.value("lidar_mode", j.value("lidar_mode", ""));
    m.columns_per_frame = fmt.at("columns_per_frame").get<int>();
    m.columns_per_packet = fmt.at("columns_per_packet").get<int>();
    m.pixels_per_column = fmt.at("pixels_per_column").get<int>();
    m.column_first = 0;
    m.column_last = m.columns_per_frame - 1;
    if (fmt.contains("column_window")) {
      m.column_first = fmt["column_window"][0].get<int>();
      m.column_last = fmt["column_window"][1].get<int>();
    }
    m.profile_name = fmt.value("udp_profile_lidar", "LEGACY");
    if (m.profile_name == "LEGACY") m.profile = OusterProfile::Legacy;
    else if (m.profile_name == "RNG19_RFL8_SIG16_NIR16") m.profile = OusterProfile::Rng19Rfl8Sig16Nir16;
    else if (m.profile_name == "RNG15_RFL8_NIR8") m.profile = OusterProfile::Rng15Rfl8Nir8;
    else throw Error("Ouster lidar profile " + m.profile_name + " is not supported (LEGACY, RNG19_RFL8_SIG16_NIR16, RNG15_RFL8_NIR8)", path);
    m.beam_altitude_deg = beams.at("beam_altitude_angles").get<std::vector<double>>();
    m.beam_azimuth_deg = beams.at("beam_azimuth_angles").get<std::vector<double>>();
    if (beams.contains("beam_to_lidar_transform")) {
      const Eigen::Matrix4d b = matrix4(beams["beam_to_lidar_transform"], "beam_to_lidar_transform", path);
      m.beam_offset_x_mm = b(0, 3);
      m.beam_offset_z_mm = b(2, 3);
    } else {
      m.beam_offset_x_mm = beams.value("lidar_origin_to_beam_origin_mm", 0.0);
    }
    m.lidar_to_sensor = matrix4(lidar.at("lidar_to_sensor_transform"), "lidar_to_sensor_transform", path);
    m.imu_to_sensor = matrix4(imu.at("imu_to_sensor_transform"), "imu_to_sensor_transform", path);
    m.udp_port_lidar = cfg.value("udp_port_lidar", j.value("udp_port_lidar", 7502));
    m.udp_port_imu = cfg.value("udp_port_imu", j.value("udp_port_imu", 7503));
    if (m.pixels_per_column <= 0 || m.columns_per_frame <= 0 || m.columns_per_packet <= 0 ||
        int(m.beam_altitude_deg.size()) != m.pixels_per_column || int(m.beam_azimuth_deg.size()) != m.pixels_per_column)
      throw Error("Ouster metadata: beam angle count differs from pixels_per_column", path);
    return m;
  } catch (const json::exception& e) {
    throw Error(std::string("Ouster metadata lacks a field: ") + e.what(), path);
  }
}

std::string find_ouster_metadata(const std::string& pcap_path) {
  const fs::path p(pcap_path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string stem = p.stem().string();
  std::string best, only;
  std::size_t jsons = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    ++jsons;
    only = e.path().string();
    const std::string s = e.path().stem().string();
    if (stem.rfind(s, 0) == 0 && s.size() > fs::path(best).stem().string().size()) best = e.path().string();
  }
  if (!best.empty()) return best;
  if (jsons == 1) return only;
  throw Error("no Ouster metadata .json beside the pcap (give it with --meta)", pcap_path);
}

OusterRecording read_ouster_pcap(const std::string& pcap_path, const OusterMetadata& m) {
  const std::string bytes = read_file(pcap_path);
  const PcapContents cap = read_pcap_udp(bytes, pcap_path);
  const Layout L = layout_of(m.profile);
  const std::size_t packet_size = L.packet(m.pixels_per_column, m.columns_per_packet);
  const std::size_t col_size = L.column(m.pixels_per_column);
  const bool legacy = m.profile == OusterProfile::Legacy;

  // Per beam: direction and beam-origin offset in the lidar frame, then to the sensor frame.
  const int H = m.pixels_per_column, W = m.columns_per_frame;
  std::vector<double> alt(H), azi(H);
  for (int i = 0; i < H; ++i) {
    alt[i] = m.beam_altitude_deg[i] * M_PI / 180.0;
    azi[i] = -m.beam_azimuth_deg[i] * M_PI / 180.0;
  }
  const Eigen::Matrix3d R = m.lidar_to_sensor.block<3, 3>(0, 0);
  const Eigen::Vector3d t_m = m.lidar_to_sensor.block<3, 1>(0, 3) * 1e-3;
  const double n_x = m.beam_offset_x_mm * 1e-3, n_z = m.beam_offset_z_mm * 1e-3;

  OusterRecording rec;
  // A scan is the run of packets with one frame id (ids wrap at 65536 in long captures).
  std::vector<ScanBuilder> built;
  for (const UdpDatagram& d : cap.datagrams) {
    const bool is_lidar = d.payload.size() == packet_size && (d.dst_port == m.udp_port_lidar || d.payload.size() != 48);
    const bool is_imu = d.payload.size() == 48;
    const io::ByteReader r(d.payload, pcap_path);
    if (is_imu) {
      // sys_ts, accel_ts, gyro_ts (ns), accel xyz (g), gyro xyz (deg/s).
      ImuSample s;
      s.t = double(r.read<std::uint64_t>(16)) * 1e-9;
      for (int k = 0; k < 3; ++k) {
        s.acc[k] = double(r.read<float>(24 + 4 * k)) * 9.80665;
        s.gyro[k] = double(r.read<float>(36 + 4 * k)) * M_PI / 180.0;
      }
      rec.imu.push_back(s);
      ++rec.imu_packets;
      continue;
    }
    if (!is_lidar) {
      ++rec.other_packets;
      continue;
    }
    ++rec.lidar_packets;
    const std::uint32_t frame_id = legacy ? r.read<std::uint16_t>(10) : r.read<std::uint16_t>(2);
    if (built.empty() || built.back().scan.frame_id != frame_id) {
      built.emplace_back();
      built.back().scan.frame_id = frame_id;
    }
    ScanBuilder& b = built.back();
    for (int c = 0; c < m.columns_per_packet; ++c) {
      const std::size_t col = L.packet_header + std::size_t(c) * col_size;
      const std::uint64_t ts = r.read<std::uint64_t>(col);
      const std::uint16_t mid = r.read<std::uint16_t>(col + 8);
      const bool valid = legacy ? r.read<std::uint32_t>(col + col_size - 4) == 0xffffffffu
                                : (r.read<std::uint16_t>(col + 10) & 1) != 0;
      if (!valid || mid >= W) continue;
      ++b.scan.columns;
      b.scan.pixels += std::size_t(H);
      if (b.t0 == 0 || ts < b.t0) b.t0 = ts;
      const double enc = 2.0 * M_PI * (1.0 - double(mid) / W);
      const char* px0 = d.payload.data() + col + L.column_header;
      for (int i = 0; i < H; ++i) {
        const char* px = px0 + std::size_t(i) * L.pixel;
        double range_mm = 0.0, refl = 0.0;
        switch (m.profile) {
          case OusterProfile::Legacy:
            range_mm = io::ByteReader::load<std::uint32_t>(px, io::Endian::Little) & 0x000fffff;
            refl = io::ByteReader::load<std::uint16_t>(px + 4, io::Endian::Little);
            break;
          case OusterProfile::Rng19Rfl8Sig16Nir16:
            range_mm = io::ByteReader::load<std::uint32_t>(px, io::Endian::Little) & 0x0007ffff;
            refl = std::uint8_t(px[4]);
            break;
          case OusterProfile::Rng15Rfl8Nir8:  // range in units of 8 mm
            range_mm = double(io::ByteReader::load<std::uint16_t>(px, io::Endian::Little) & 0x7fff) * 8.0;
            refl = std::uint8_t(px[2]);
            break;
        }
        if (range_mm == 0.0) continue;  // no return
        const double r_m = range_mm * 1e-3;
        const double a = enc + azi[i];
        const Eigen::Vector3d p_lidar((r_m - n_x) * std::cos(a) * std::cos(alt[i]) + n_x * std::cos(enc),
                                      (r_m - n_x) * std::sin(a) * std::cos(alt[i]) + n_x * std::sin(enc),
                                      (r_m - n_x) * std::sin(alt[i]) + n_z);
        b.scan.cloud.xyz.push_back(R * p_lidar + t_m);
        b.scan.cloud.intensity.push_back(float(refl));
        b.scan.cloud.ring.push_back(std::uint16_t(i));
        b.abs_ns.push_back(ts);
      }
    }
  }
  for (ScanBuilder& b : built) {
    b.scan.cloud.stamp = double(b.t0) * 1e-9;
    b.scan.cloud.time.resize(b.abs_ns.size());
    for (std::size_t k = 0; k < b.abs_ns.size(); ++k) b.scan.cloud.time[k] = float(double(b.abs_ns[k] - b.t0) * 1e-9);
    rec.scans.push_back(std::move(b.scan));
  }
  std::sort(rec.imu.begin(), rec.imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  return rec;
}

}  // namespace sylva::ros
