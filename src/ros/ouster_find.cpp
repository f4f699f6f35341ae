// The metadata .json beside an Ouster pcap. The SDK and Ouster Studio name a capture
// "<metadata stem>_<suffix>.pcap" or its metadata "<pcap stem>_0.json" / "<pcap stem>.1.json"
// (one per sensor); people rename either. When the names leave a choice, the packets decide.
#include <algorithm>
#include <filesystem>

#include "ouster_packets.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva/ros/pcap.hpp"

namespace sylva::ros {
namespace fs = std::filesystem;
namespace {

bool extends(const std::string& longer, const std::string& stem) {
  return longer.size() > stem.size() && longer.rfind(stem, 0) == 0 && std::string("_.-").find(longer[stem.size()]) != std::string::npos;
}

// 2: lidar packets of the metadata's size, port (and serial) are in the capture; 1: IMU packets only.
int match(const PcapContents& cap, const OusterMetadata& m) {
  const ouster::PacketLayout L = ouster::lidar_layout(m);
  const std::size_t imu = ouster::imu_packet_size(m);
  int best = 0;
  for (const UdpDatagram& d : cap.datagrams) {
    if (m.profile != OusterProfile::Off && d.dst_port == m.udp_port_lidar && d.payload.size() == L.packet_size() &&
        (!m.serial || m.header == OusterHeader::Legacy || ouster::read_header(L, d.payload).serial == m.serial))
      return 2;
    if (imu && d.dst_port == m.udp_port_imu && d.payload.size() == imu) best = 1;
  }
  return best;
}

// The first of `names` (sorted) whose metadata reads and best matches the capture; "" if none.
std::string best_match(const std::string& pcap_path, const std::vector<std::string>& names) {
  const std::string bytes = read_file(pcap_path);
  const PcapContents cap = read_pcap_udp(bytes, pcap_path);
  std::string best;
  int best_score = 0;
  for (const std::string& n : names) {
    int score = 0;
    try {
      score = match(cap, read_ouster_metadata(n));
    } catch (const Error&) {  // not an Ouster metadata file, or a broken one: not this capture's
      continue;
    }
    if (score > best_score) {
      best = n;
      best_score = score;
    }
  }
  return best;
}

}  // namespace

std::string find_ouster_metadata(const std::string& pcap_path) {
  const fs::path p(pcap_path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string stem = p.stem().string();
  std::vector<std::string> all, named;
  std::string prefix;  // the json whose stem is the longest prefix of the pcap's
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    const std::string s = e.path().stem().string(), path = e.path().string();
    if (s == stem) return path;
    all.push_back(path);
    if (extends(s, stem)) named.push_back(path);
    if (!s.empty() && stem.rfind(s, 0) == 0 && s.size() > fs::path(prefix).stem().string().size()) prefix = path;
  }
  if (!prefix.empty()) named.push_back(prefix);
  std::sort(all.begin(), all.end());
  std::sort(named.begin(), named.end());
  if (named.size() == 1) return named.front();
  if (named.empty() && all.size() == 1) return all.front();
  if (all.empty()) throw Error("no Ouster metadata .json beside the pcap (give it with --meta)", pcap_path);
  const std::string best = best_match(pcap_path, named.empty() ? all : named);
  if (!best.empty()) return best;
  if (!named.empty()) return named.front();
  throw Error("none of the " + std::to_string(all.size()) + " .json beside the pcap matches its packets (give the metadata with --meta)",
              pcap_path);
}

}  // namespace sylva::ros
