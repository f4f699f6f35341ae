// An Ouster pcap -> the scans and IMU samples of one sensor. Which packets are that sensor's: the
// lidar packets of the profile's size on its lidar port (user manual, "Sensor Configuration",
// udp_port_lidar / udp_port_imu), from one source address, carrying its serial number when the
// header has one ("Packet Header", prod_sn); the IMU packets on its IMU port from that address.
#include <algorithm>
#include <map>
#include <set>

#include "ouster_packets.hpp"
#include "ouster_scans.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva/ros/pcap.hpp"

namespace sylva::ros {
namespace {
using ouster::PacketLayout;

std::string ip_text(std::uint32_t ip) {
  return std::to_string(ip >> 24) + "." + std::to_string((ip >> 16) & 255) + "." + std::to_string((ip >> 8) & 255) +
         "." + std::to_string(ip & 255);
}

// --sensor: a lidar UDP port, a serial number, or the sensor's IPv4 address.
struct Selector {
  int port = -1;  // -1: the metadata's
  std::uint64_t serial = 0;
  bool serial_given = false;  // by --sensor, not by the metadata
  std::uint32_t ip = 0;       // 0: any
};

Selector parse_sensor(const std::string& s, const OusterMetadata& m) {
  Selector sel;
  sel.serial = m.serial;
  if (s.empty()) return sel;
  if (s.size() <= 19 && s.find_first_not_of("0123456789") == std::string::npos) {
    const std::uint64_t v = std::stoull(s);
    if (v <= 65535) sel.port = int(v);
    else sel.serial = v, sel.serial_given = true;
    return sel;
  }
  unsigned a, b, c, d;
  char tail;
  if (std::sscanf(s.c_str(), "%u.%u.%u.%u%c", &a, &b, &c, &d, &tail) == 4 && a < 256 && b < 256 && c < 256 && d < 256) {
    sel.ip = (a << 24) | (b << 16) | (c << 8) | d;
    return sel;
  }
  throw Error("--sensor is a lidar UDP port, a sensor serial number or the sensor's IPv4 address", s);
}

// Which lidar packets to decode: one port, one source (0: any), one serial (0: any).
struct Choice {
  int port = 0;
  std::uint32_t ip = 0;
  std::uint64_t serial = 0;
};

struct Stream {
  std::size_t packets = 0, serial_matches = 0, first = 0;
};
using Streams = std::map<std::pair<int, std::uint32_t>, Stream>;  // by (port, source)

// Packets of the profile's size, by port and source.
Streams lidar_streams(const PcapContents& cap, const PacketLayout& L, const Selector& sel) {
  Streams streams;
  for (std::size_t k = 0; k < cap.datagrams.size(); ++k) {
    const UdpDatagram& d = cap.datagrams[k];
    if (d.payload.size() != L.packet_size() || (sel.ip && d.src_ip != sel.ip)) continue;
    auto [it, fresh] = streams.try_emplace({d.dst_port, d.src_ip});
    if (fresh) it->second.first = k;
    ++it->second.packets;
    if (sel.serial && ouster::read_header(L, d.payload).serial == sel.serial) ++it->second.serial_matches;
  }
  return streams;
}

int choose_port(const Streams& streams, const OusterMetadata& m, const Selector& sel, OusterRecording& rec,
                const std::string& path) {
  if (sel.serial_given) {
    for (const auto& [key, s] : streams)
      if (s.serial_matches) return key.first;
    throw Error("no " + m.profile_name + " lidar packets carry the serial number " + std::to_string(sel.serial), path);
  }
  const int want = sel.port >= 0 ? sel.port : m.udp_port_lidar;
  std::set<int> ports;
  for (const auto& s : streams) ports.insert(s.first.first);
  if (ports.count(want)) return want;
  if (sel.port < 0 && ports.size() == 1) {
    rec.notes.push_back("no lidar packets on the metadata's port " + std::to_string(want) + ": decoded port " +
                        std::to_string(*ports.begin()));
    return *ports.begin();
  }
  std::string list;
  for (int p : ports) list += (list.empty() ? "" : ", ") + std::to_string(p);
  throw Error("no " + m.profile_name + " lidar packets on UDP port " + std::to_string(want) +
                  "; packets of that size arrive on ports " + list + ": choose one with --sensor PORT",
              path);
}

// The sources on the chosen port: those sending the serial number when one does; else the first.
void choose_source(const Streams& streams, const OusterMetadata& m, const Selector& sel, Choice& c, OusterRecording& rec) {
  std::vector<std::pair<std::size_t, std::uint32_t>> sources;  // (first packet, address)
  bool serial_seen = false;
  for (const auto& [key, s] : streams)
    if (key.first == c.port) serial_seen |= s.serial_matches > 0;
  for (const auto& [key, s] : streams)
    if (key.first == c.port && (!serial_seen || s.serial_matches > 0)) sources.emplace_back(s.first, key.second);
  std::sort(sources.begin(), sources.end());
  if (serial_seen) c.serial = sel.serial;
  else if (sel.serial && m.header != OusterHeader::Legacy)
    rec.notes.push_back("no lidar packet carries the metadata's serial number " + std::to_string(sel.serial) + ": decoded them all");
  c.ip = sources.size() == 1 || !c.serial ? sources.front().second : 0;
  if (sources.size() > 1 && !c.serial)
    rec.notes.push_back(std::to_string(sources.size()) + " sources send lidar packets to port " + std::to_string(c.port) +
                        ": decoded " + ip_text(c.ip) + " (choose another with --sensor ADDRESS)");
}

Choice choose_lidar(const PcapContents& cap, const OusterMetadata& m, const PacketLayout& L, const Selector& sel,
                    OusterRecording& rec, const std::string& path) {
  if (m.profile == OusterProfile::Off) return {};
  const Streams streams = lidar_streams(cap, L, sel);
  if (streams.empty()) return {};
  Choice c;
  c.port = choose_port(streams, m, sel, rec, path);
  choose_source(streams, m, sel, c, rec);
  return c;
}

// The IMU port: the metadata's; else the only port where the lidar's source sends IMU packets.
int choose_imu_port(const PcapContents& cap, const OusterMetadata& m, const Choice& lidar, OusterRecording& rec) {
  const std::size_t size = ouster::imu_packet_size(m);
  if (size == 0) return 0;
  std::set<int> ports;
  for (const UdpDatagram& d : cap.datagrams)
    if (d.payload.size() == size && (!lidar.ip || d.src_ip == lidar.ip)) ports.insert(d.dst_port);
  if (ports.count(m.udp_port_imu) || ports.empty()) return m.udp_port_imu;
  if (!lidar.ip || ports.size() > 1) return m.udp_port_imu;  // nothing to tell the sensor's IMU from others
  rec.notes.push_back("no IMU packets on the metadata's port " + std::to_string(m.udp_port_imu) + ": decoded port " +
                      std::to_string(*ports.begin()));
  return *ports.begin();
}

// The IMU source when no lidar packet says which: the first that sends to the port.
std::uint32_t choose_imu_source(const PcapContents& cap, const OusterMetadata& m, int port, const Choice& lidar) {
  if (lidar.ip || lidar.serial) return lidar.ip;
  for (const UdpDatagram& d : cap.datagrams)
    if (d.dst_port == port && d.payload.size() == ouster::imu_packet_size(m)) return d.src_ip;
  return 0;
}

bool is_lidar(const UdpDatagram& d, const PacketLayout& L, const Choice& c) {
  return c.port && d.payload.size() == L.packet_size() && d.dst_port == c.port && (!c.ip || d.src_ip == c.ip);
}

// Firmware 3.1 on ends packets with a CRC, earlier firmware with a constant: a stream carries CRCs
// when one of its first packets' does match.
bool stream_has_crc(const PcapContents& cap, const PacketLayout& L, const Choice& c) {
  int checked = 0;
  for (const UdpDatagram& d : cap.datagrams) {
    if (!is_lidar(d, L, c)) continue;
    if (ouster::crc_matches(L, d.payload) == true) return true;
    if (++checked == 8) break;
  }
  return false;
}

// No lidar packet decoded: say what was expected and what the lidar port did carry.
void note_mismatch(const PcapContents& cap, const OusterMetadata& m, const PacketLayout& L, OusterRecording& rec) {
  if (m.profile == OusterProfile::Off || rec.lidar_packets > 0) return;
  std::map<std::size_t, std::size_t> sizes;  // on the metadata's lidar port
  for (const UdpDatagram& d : cap.datagrams)
    if (d.dst_port == m.udp_port_lidar) ++sizes[d.payload.size()];
  std::string seen;
  for (const auto& [size, count] : sizes) seen += (seen.empty() ? "" : ", ") + std::to_string(count) + " of " + std::to_string(size) + " bytes";
  rec.notes.push_back("no " + m.profile_name + " lidar packets (" + std::to_string(L.packet_size()) + " bytes for " +
                      std::to_string(m.pixels_per_column) + " beams x " + std::to_string(m.columns_per_packet) +
                      " columns) in the capture" +
                      (seen.empty() ? "" : "; port " + std::to_string(m.udp_port_lidar) + " has " + seen + ": is this its metadata?"));
}

}  // namespace

OusterRecording read_ouster_pcap(const std::string& pcap_path, const OusterMetadata& m, const std::string& sensor) {
  const std::string bytes = read_file(pcap_path);
  const PcapContents cap = read_pcap_udp(bytes, pcap_path);
  const PacketLayout L = ouster::lidar_layout(m);
  const std::size_t imu_size = ouster::imu_packet_size(m);
  OusterRecording rec;
  const Selector sel = parse_sensor(sensor, m);
  const Choice lidar = choose_lidar(cap, m, L, sel, rec, pcap_path);
  const std::uint64_t imu_serial = lidar.serial ? lidar.serial : sel.serial;  // ACCEL32_GYRO32_NMEA packets carry it
  rec.lidar_port = lidar.port;
  rec.imu_port = choose_imu_port(cap, m, lidar, rec);
  const std::uint32_t imu_ip = choose_imu_source(cap, m, rec.imu_port, lidar);
  const bool crc = stream_has_crc(cap, L, lidar);
  ouster::ScanAssembler scans(m, L);
  for (const UdpDatagram& d : cap.datagrams) {
    const std::size_t n = d.payload.size();
    const bool lidar_size = lidar.port && n == L.packet_size(), imu_size_ok = imu_size && n == imu_size;
    if (is_lidar(d, L, lidar)) {
      const ouster::PacketHeader h = ouster::read_header(L, d.payload);
      if (lidar.serial && h.serial != lidar.serial) ++rec.other_sensor_packets;
      else if (crc && ouster::crc_matches(L, d.payload) == false) ++rec.bad_packets;
      else {
        ++rec.lidar_packets;
        scans.add(d.payload, h);
      }
    } else if (imu_size_ok && d.dst_port == rec.imu_port && (!imu_ip || d.src_ip == imu_ip)) {
      const std::uint64_t sn = ouster::imu_serial(m, d.payload);
      if (imu_serial && sn && sn != imu_serial) ++rec.other_sensor_packets;
      else {
        ++rec.imu_packets;
        ouster::read_imu(m, d.payload, rec.imu);
      }
    } else if (lidar_size || imu_size_ok) ++rec.other_sensor_packets;
    else if (lidar.port && d.dst_port == lidar.port) ++rec.bad_packets;  // damaged, or another profile
    else ++rec.other_packets;
  }
  rec.scans = scans.finish();
  rec.duplicate_columns = scans.duplicate_columns();
  if (cap.incomplete) rec.notes.push_back(std::to_string(cap.incomplete) + " datagrams miss an IPv4 fragment");
  note_mismatch(cap, m, L, rec);
  std::stable_sort(rec.imu.begin(), rec.imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  return rec;
}

}  // namespace sylva::ros
