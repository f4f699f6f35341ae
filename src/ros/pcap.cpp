#include "sylva/ros/pcap.hpp"

#include <map>
#include <tuple>

#include "sylva/core/error.hpp"
#include "sylva/io/byte_reader.hpp"

namespace sylva::ros {
namespace {

using io::ByteReader;
using io::Endian;

constexpr std::uint32_t kLinkEthernet = 1, kLinkRaw = 101, kLinkIpv4 = 228, kLinkLinuxSll = 113;

struct Fragments {
  std::map<std::uint32_t, std::string> pieces;  // by byte offset
  std::uint32_t total = 0;                       // known once the last piece arrived
  std::uint16_t src_port = 0, dst_port = 0;
};

}  // namespace

PcapContents read_pcap_udp(const std::string& bytes, const std::string& source) {
  const ByteReader r(bytes, source);
  const std::uint32_t magic = r.read<std::uint32_t>(0, Endian::Little, "pcap magic");
  Endian e = Endian::Little;
  double sub = 1e-6;
  switch (magic) {
    case 0xa1b2c3d4: break;
    case 0xa1b23c4d: sub = 1e-9; break;
    case 0xd4c3b2a1: e = Endian::Big; break;
    case 0x4d3cb2a1: e = Endian::Big; sub = 1e-9; break;
    default: throw Error("not a pcap file (bad magic; pcapng is not supported)", source);
  }
  const std::uint32_t link = r.read<std::uint32_t>(20, e, "link type") & 0x0fffffff;
  if (link != kLinkEthernet && link != kLinkRaw && link != kLinkIpv4 && link != kLinkLinuxSll)
    throw Error("pcap link type " + std::to_string(link) + " is not supported (Ethernet, raw IP, Linux cooked)", source);

  PcapContents out;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint16_t>, Fragments> partial;
  std::size_t off = 24;
  while (off < bytes.size()) {
    const double t = r.read<std::uint32_t>(off, e, "record time") + sub * r.read<std::uint32_t>(off + 4, e, "record time");
    const std::uint32_t incl = r.read<std::uint32_t>(off + 8, e, "record length");
    const std::string_view frame = r.bytes(off + 16, incl, "captured packet");
    off += 16 + std::size_t(incl);
    ++out.frames;
    const ByteReader f(frame, source);
    std::size_t ip = 0;
    if (link == kLinkEthernet) {
      std::size_t type_at = 12;
      if (frame.size() < 14) { ++out.non_udp; continue; }
      std::uint16_t type = f.read<std::uint16_t>(type_at, Endian::Big);
      while ((type == 0x8100 || type == 0x88a8) && frame.size() >= type_at + 6) {  // VLAN tags
        type_at += 4;
        type = f.read<std::uint16_t>(type_at, Endian::Big);
      }
      if (type != 0x0800) { ++out.non_udp; continue; }
      ip = type_at + 2;
    } else if (link == kLinkLinuxSll) {
      if (frame.size() < 16 || f.read<std::uint16_t>(14, Endian::Big) != 0x0800) { ++out.non_udp; continue; }
      ip = 16;
    }
    if (frame.size() < ip + 20 || (std::uint8_t(frame[ip]) >> 4) != 4) { ++out.non_udp; continue; }
    const std::size_t ihl = std::size_t(std::uint8_t(frame[ip]) & 0x0f) * 4;
    const std::uint16_t total = f.read<std::uint16_t>(ip + 2, Endian::Big);
    const std::uint16_t id = f.read<std::uint16_t>(ip + 4, Endian::Big);
    const std::uint16_t frag = f.read<std::uint16_t>(ip + 6, Endian::Big);
    const std::uint8_t proto = std::uint8_t(frame[ip + 9]);
    if (proto != 17) { ++out.non_udp; continue; }
    if (ihl < 20 || total < ihl) throw Error("corrupt IPv4 header in record " + std::to_string(out.frames), source);
    // A truncated capture (snaplen) keeps fewer bytes than the IP length says.
    const std::string_view body = f.bytes(ip + ihl, std::size_t(total) - ihl, "IPv4 payload");
    const bool more = frag & 0x2000;
    const std::uint32_t frag_off = std::uint32_t(frag & 0x1fff) * 8;
    std::string datagram;
    std::uint16_t sport = 0, dport = 0;
    if (!more && frag_off == 0) {
      datagram.assign(body);
    } else {
      const auto key = std::make_tuple(f.read<std::uint32_t>(ip + 12, Endian::Big), f.read<std::uint32_t>(ip + 16, Endian::Big), id);
      Fragments& fr = partial[key];
      fr.pieces[frag_off] = std::string(body);
      if (!more) fr.total = frag_off + std::uint32_t(body.size());
      if (fr.total == 0) continue;
      std::uint32_t have = 0;  // contiguous bytes from 0
      for (const auto& [o, p] : fr.pieces)
        if (o == have) have += std::uint32_t(p.size());
      if (have < fr.total) continue;
      for (const auto& [o, p] : fr.pieces) datagram += p;
      partial.erase(key);
    }
    if (datagram.size() < 8) throw Error("UDP datagram shorter than its header in record " + std::to_string(out.frames), source);
    const ByteReader u(datagram, source);
    sport = u.read<std::uint16_t>(0, Endian::Big);
    dport = u.read<std::uint16_t>(2, Endian::Big);
    const std::uint16_t ulen = u.read<std::uint16_t>(4, Endian::Big);
    if (ulen < 8 || ulen > datagram.size()) throw Error("UDP length field is wrong in record " + std::to_string(out.frames), source);
    out.datagrams.push_back({t, sport, dport, datagram.substr(8, ulen - 8), f.read<std::uint32_t>(ip + 12, Endian::Big)});
  }
  out.incomplete = partial.size();
  return out;
}

}  // namespace sylva::ros
