#include "sylva/ros/recording_info.hpp"

#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/ros/bag.hpp"
#include "sylva/ros/ouster.hpp"

namespace sylva::ros {
using nlohmann::json;

bool is_recording(const std::string& path) {
  const io::FileKind k = io::detect_kind(path);
  return k == io::FileKind::Mcap || k == io::FileKind::Rosbag2 || k == io::FileKind::Pcap;
}

namespace {

json describe_bag(const std::string& path) {
  const auto bag = open_bag(path);
  json j;
  const json s = bag->storage();
  j["format"] = "ROS 2 bag (" + s.value("storage", std::string("?")) + ")";
  j["storage"] = s;
  json topics = json::array();
  std::uint64_t total = 0;
  for (const auto& t : bag->topics()) {
    topics.push_back({{"name", t.name}, {"type", t.type}, {"serialization_format", t.serialization_format},
                      {"message_count", t.message_count}});
    total += t.message_count;
  }
  j["topics"] = topics;
  j["messages"] = total;
  const auto start = s.value("start_time_ns", std::int64_t(0)), end = s.value("end_time_ns", std::int64_t(0));
  if (total > 0) {
    j["start_time_s"] = double(start) * 1e-9;
    j["duration_s"] = double(end - start) * 1e-9;
  }
  return j;
}

const char* header_name(OusterHeader h) {
  return h == OusterHeader::Fusa ? "FUSA" : h == OusterHeader::Standard ? "STANDARD" : "LEGACY";
}

json describe_sensor(const OusterMetadata& m) {
  return {{"prod_line", m.prod_line}, {"firmware", m.firmware}, {"lidar_mode", m.lidar_mode},
          {"udp_profile_lidar", m.profile_name}, {"udp_profile_imu", m.imu_profile_name},
          {"header_type", header_name(m.header)}, {"returns", m.returns()}, {"beams", m.pixels_per_column},
          {"columns_per_frame", m.columns_per_frame}, {"column_window", {m.column_first, m.column_last}},
          {"window_columns", m.window_columns()}, {"serial", m.serial},
          {"udp_port_lidar", m.udp_port_lidar}, {"udp_port_imu", m.udp_port_imu}, {"metadata_layout", m.layout}};
}

json describe_pcap(const std::string& path, const std::string& meta_path, const std::string& sensor) {
  const std::string meta_file = meta_path.empty() ? find_ouster_metadata(path) : meta_path;
  const OusterMetadata meta = read_ouster_metadata(meta_file);
  const OusterRecording rec = read_ouster_pcap(path, meta, sensor);
  json j;
  j["format"] = "Ouster pcap";
  j["metadata"] = meta_file;
  j["sensor"] = describe_sensor(meta);
  j["packets"] = {{"lidar", rec.lidar_packets}, {"imu", rec.imu_packets}, {"other_sensor", rec.other_sensor_packets},
                  {"damaged", rec.bad_packets}, {"other", rec.other_packets}, {"lidar_port", rec.lidar_port},
                  {"imu_port", rec.imu_port}};
  j["scans"] = rec.scans.size();
  json scans = json::array();
  std::size_t points = 0;
  for (const auto& s : rec.scans) {
    scans.push_back({{"frame_id", s.frame_id}, {"points", s.cloud.size()}, {"second_returns", s.second_returns},
                     {"columns", s.columns}, {"partial", s.partial()}, {"pixels", s.pixels}, {"stamp", s.cloud.stamp}});
    points += s.cloud.size();
  }
  j["scan_list"] = scans;
  j["points"] = points;
  j["duplicate_columns"] = rec.duplicate_columns;
  const auto& imu = rec.imu;
  j["imu"] = {{"samples", imu.size()},
              {"rate_hz_measured", imu.size() > 1 ? double(imu.size() - 1) / (imu.back().t - imu.front().t) : 0.0}};
  if (!rec.scans.empty())
    j["duration_s"] = rec.scans.back().cloud.stamp - rec.scans.front().cloud.stamp;
  j["notes"] = rec.notes;
  return j;
}

}  // namespace

json describe_recording(const std::string& path, const std::string& ouster_meta, const std::string& ouster_sensor) {
  const io::FileKind kind = io::detect_kind(path);
  json j;
  if (kind == io::FileKind::Pcap) j = describe_pcap(path, ouster_meta, ouster_sensor);
  else if (kind == io::FileKind::Mcap || kind == io::FileKind::Rosbag2) j = describe_bag(path);
  else throw Error(std::string("not a recording but a ") + io::to_string(kind), path);
  if (!ouster_meta.empty() && kind != io::FileKind::Pcap) throw Error("--meta applies to Ouster pcap files only", ouster_meta);
  if (!ouster_sensor.empty() && kind != io::FileKind::Pcap) throw Error("--sensor applies to Ouster pcap files only", ouster_sensor);
  j["path"] = path;
  j["kind"] = io::to_string(kind);
  return j;
}

namespace {

void format_pcap_text(const json& j, std::ostringstream& os) {
  const json& m = j["sensor"];
  const json& p = j["packets"];
  os << "  sensor: " << m["prod_line"].get<std::string>() << " " << m["firmware"].get<std::string>() << ", "
     << m["lidar_mode"].get<std::string>() << ", " << m["udp_profile_lidar"].get<std::string>() << " ("
     << m["returns"].dump() << (m["returns"] == 1 ? " return" : " returns") << ", " << m["header_type"].get<std::string>()
     << " header, IMU " << m["udp_profile_imu"].get<std::string>() << "), " << m["beams"].dump() << " beams\n";
  os << "  columns: " << m["window_columns"].dump() << " of " << m["columns_per_frame"].dump() << " per frame (window "
     << m["column_window"][0].dump() << ".." << m["column_window"][1].dump() << ")\n";
  os << "  metadata: " << j["metadata"].get<std::string>() << " (" << m["metadata_layout"].get<std::string>() << " layout)\n";
  os << "  packets: " << p["lidar"].dump() << " lidar (port " << p["lidar_port"].dump() << "), " << p["imu"].dump()
     << " IMU (port " << p["imu_port"].dump() << ")";
  if (p["other_sensor"] != 0) os << ", " << p["other_sensor"].dump() << " of other sensors or ports";
  if (p["damaged"] != 0) os << ", " << p["damaged"].dump() << " damaged";
  os << "\n  scans: " << j["scans"].dump();
  const char* sep = " (points: ";
  for (const auto& s : j["scan_list"]) {
    os << sep << s["points"].dump();
    if (s["partial"].get<bool>()) os << " [" << s["columns"].dump() << " columns]";
    sep = " ";
  }
  os << (j["scan_list"].empty() ? "\n" : ")\n");
  if (m["returns"] != 1) {
    std::size_t second = 0;
    for (const auto& s : j["scan_list"]) second += s["second_returns"].get<std::size_t>();
    os << "  second returns: " << second << " points (extra field \"return\" = 2)\n";
  }
  os << "  imu: " << j["imu"]["samples"].dump() << " samples at " << j["imu"]["rate_hz_measured"].get<double>() << " Hz\n";
  for (const auto& n : j["notes"]) os << "  note: " << n.get<std::string>() << "\n";
}

}  // namespace

std::string format_recording_text(const json& j) {
  std::ostringstream os;
  os << j.value("path", "") << ": " << j.value("format", "") << "\n";
  if (j.contains("topics")) {
    const json& s = j["storage"];
    if (s.contains("index")) os << "  index: " << s["index"].get<std::string>() << ", chunks: " << s.value("chunks", 0) << "\n";
    os << "  messages: " << j["messages"].dump() << "\n";
    if (j.contains("duration_s")) os << "  duration: " << j["duration_s"].get<double>() << " s\n";
    os << "  topics:\n";
    for (const auto& t : j["topics"])
      os << "    " << t["name"].get<std::string>() << "  " << t["type"].get<std::string>() << "  "
         << t["message_count"].dump() << "\n";
    if (s.contains("metadata_count_mismatch"))
      os << "  warning: metadata.yaml counts differ: " << s["metadata_count_mismatch"].dump() << "\n";
  } else {
    format_pcap_text(j, os);
  }
  return os.str();
}

}  // namespace sylva::ros
