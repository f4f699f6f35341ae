#pragma once
// UDP datagrams out of a libpcap capture (.pcap, microsecond or nanosecond stamps, either
// byte order; Ethernet with optional VLAN tags, Linux cooked, or raw IPv4), with IPv4
// fragments reassembled: a sensor's 8 kB lidar packets cross a 1500-byte MTU in pieces.
#include <cstdint>
#include <string>
#include <vector>

namespace sylva::ros {

struct UdpDatagram {
  double capture_time = 0.0;  // s, the capturing host's clock
  std::uint16_t src_port = 0, dst_port = 0;
  std::string payload;
  std::uint32_t src_ip = 0;  // IPv4 source address (tells sensors sending to one port apart)
};

struct PcapContents {
  std::vector<UdpDatagram> datagrams;
  std::size_t frames = 0;        // capture records
  std::size_t non_udp = 0;       // records that are not IPv4/UDP (ARP, IPv6, ...)
  std::size_t incomplete = 0;    // fragmented datagrams missing a piece
};

// Throws sylva::Error for a file that is not a pcap or whose records run past its end.
PcapContents read_pcap_udp(const std::string& bytes, const std::string& source);

}  // namespace sylva::ros
