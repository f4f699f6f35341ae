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

json describe_pcap(const std::string& path, const std::string& meta_path) {
  const std::string meta_file = meta_path.empty() ? find_ouster_metadata(path) : meta_path;
  const OusterMetadata meta = read_ouster_metadata(meta_file);
  const OusterRecording rec = read_ouster_pcap(path, meta);
  json j;
  j["format"] = "Ouster pcap";
  j["metadata"] = meta_file;
  j["sensor"] = {{"prod_line", meta.prod_line}, {"firmware", meta.firmware}, {"lidar_mode", meta.lidar_mode},
                 {"udp_profile_lidar", meta.profile_name}, {"beams", meta.pixels_per_column},
                 {"columns_per_frame", meta.columns_per_frame}};
  j["packets"] = {{"lidar", rec.lidar_packets}, {"imu", rec.imu_packets}, {"other", rec.other_packets}};
  j["scans"] = rec.scans.size();
  json scans = json::array();
  std::size_t points = 0;
  for (const auto& s : rec.scans) {
    scans.push_back({{"frame_id", s.frame_id}, {"points", s.cloud.size()}, {"columns", s.columns},
                     {"pixels", s.pixels}, {"stamp", s.cloud.stamp}});
    points += s.cloud.size();
  }
  j["scan_list"] = scans;
  j["points"] = points;
  const auto& imu = rec.imu;
  j["imu"] = {{"samples", imu.size()},
              {"rate_hz_measured", imu.size() > 1 ? double(imu.size() - 1) / (imu.back().t - imu.front().t) : 0.0}};
  if (!rec.scans.empty())
    j["duration_s"] = rec.scans.back().cloud.stamp - rec.scans.front().cloud.stamp;
  return j;
}

}  // namespace

json describe_recording(const std::string& path, const std::string& ouster_meta) {
  const io::FileKind kind = io::detect_kind(path);
  json j;
  if (kind == io::FileKind::Pcap) j = describe_pcap(path, ouster_meta);
  else if (kind == io::FileKind::Mcap || kind == io::FileKind::Rosbag2) j = describe_bag(path);
  else throw Error(std::string("not a recording but a ") + io::to_string(kind), path);
  if (!ouster_meta.empty() && kind != io::FileKind::Pcap) throw Error("--meta applies to Ouster pcap files only", ouster_meta);
  j["path"] = path;
  j["kind"] = io::to_string(kind);
  return j;
}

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
    const json& m = j["sensor"];
    os << "  sensor: " << m["prod_line"].get<std::string>() << " " << m["firmware"].get<std::string>() << ", "
       << m["lidar_mode"].get<std::string>() << ", " << m["udp_profile_lidar"].get<std::string>() << "\n";
    os << "  metadata: " << j["metadata"].get<std::string>() << "\n";
    os << "  scans: " << j["scans"].dump() << " (points:";
    for (const auto& s : j["scan_list"]) os << " " << s["points"].dump();
    os << ")\n";
    os << "  imu: " << j["imu"]["samples"].dump() << " samples at " << j["imu"]["rate_hz_measured"].get<double>() << " Hz\n";
  }
  return os.str();
}

}  // namespace sylva::ros
