// ASPRS LAS reader. Section names refer to the LAS 1.4 R15 specification
// (ASPRS, 2019); formats 0-3 are laid out the same way in LAS 1.0-1.3.
#include "sylva/io/las.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"

namespace sylva::io {
namespace {

constexpr Endian LE = Endian::Little;  // LAS is little-endian throughout

// Public Header Block: 227 bytes in 1.0-1.2, 235 in 1.3, 375 in 1.4.
constexpr std::size_t kMinHeaderSize = 227;
constexpr std::size_t kHeader14Size = 375;
constexpr std::size_t kVlrHeaderSize = 54;       // Variable Length Record Header
constexpr std::size_t kExtraBytesDescSize = 192;  // one "Extra Bytes" descriptor

// Base record size of a point data record format, 0 for the ones we do not read.
std::size_t base_record_size(int format) {
  switch (format) {
    case 0: return 20;
    case 1: return 28;
    case 2: return 26;
    case 3: return 34;
    case 6: return 30;
    case 7: return 36;
    case 8: return 38;
    default: return 0;
  }
}

// Fixed-size char fields are NUL-padded (often space-padded too).
std::string trimmed(std::string_view s) {
  s = s.substr(0, s.find('\0'));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return std::string(s);
}

// Shortest round-trip text; fixed notation in the everyday range so scales
// read "0.0001", not "1e-04".
std::string num(double v) {
  if (v == 0.0) v = 0.0;  // lidR writes -0 offsets; show them as 0
  char buf[64];
  const double a = std::abs(v);
  const bool fixed = a == 0.0 || (a >= 1e-6 && a < 1e15);
  const auto res = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                         : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string triple(const std::array<double, 3>& v) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); }

struct Header {
  int major = 1;
  int minor = 0;
  std::string system_id;
  std::string software;
  std::size_t header_size = 0;
  std::size_t point_offset = 0;
  std::uint32_t vlr_count = 0;
  int format = 0;
  std::size_t base_size = 0;
  std::size_t record_length = 0;
  std::uint64_t count = 0;
  std::array<double, 3> scale{}, offset{}, min{}, max{};
};

Header read_header(const ByteReader& r) {
  Header h;
  if (r.bytes(0, 4, "LAS file signature") != "LASF") throw Error("not a LAS file (bad magic)", r.source());
  r.require(0, kMinHeaderSize, "LAS public header block");
  h.major = r.read<std::uint8_t>(24);
  h.minor = r.read<std::uint8_t>(25);
  const std::string version = std::to_string(h.major) + "." + std::to_string(h.minor);
  if (h.major != 1 || h.minor > 4)
    throw Error("unsupported LAS version " + version + " (this reader handles 1.0 to 1.4)", r.source());
  h.system_id = trimmed(r.bytes(26, 32));
  h.software = trimmed(r.bytes(58, 32));

  h.header_size = r.read<std::uint16_t>(94, LE);
  if (h.header_size < kMinHeaderSize)
    throw Error("header size " + std::to_string(h.header_size) + " is smaller than the 227 bytes of a LAS header",
                r.source());
  if (h.minor >= 4 && h.header_size < kHeader14Size)
    throw Error("LAS 1.4 header size " + std::to_string(h.header_size) + " is smaller than the 375 bytes of a 1.4 header",
                r.source());
  r.require(0, h.header_size, "LAS public header block");

  h.point_offset = r.read<std::uint32_t>(96, LE);
  if (h.point_offset > r.size())
    throw Error("offset to point data " + std::to_string(h.point_offset) + " is past the end of the file (" +
                    std::to_string(r.size()) + " bytes)",
                r.source());
  if (h.point_offset < h.header_size)
    throw Error("offset to point data " + std::to_string(h.point_offset) + " lies inside the " +
                    std::to_string(h.header_size) + "-byte header",
                r.source());
  h.vlr_count = r.read<std::uint32_t>(100, LE);

  // LASzip marks compressed data by setting bit 7 (and bit 6 in its older
  // scheme) of the point format id; the records are then not fixed-size.
  const int format_byte = r.read<std::uint8_t>(104);
  if (format_byte & 0xC0)
    throw Error("LAZ compressed point data (point format byte " + std::to_string(format_byte) +
                    "); decompress with laszip first (laszip -i in.laz -o out.las)",
                r.source());
  h.format = format_byte;
  h.base_size = base_record_size(h.format);
  if (h.base_size == 0) {
    if (h.format == 4 || h.format == 5 || h.format == 9 || h.format == 10)
      throw Error("unsupported LAS point format " + std::to_string(h.format) +
                      " (waveform formats 4, 5, 9 and 10 are not read; supported: 0-3, 6-8)",
                  r.source());
    throw Error("unknown LAS point format " + std::to_string(h.format) + " (supported: 0-3, 6-8)", r.source());
  }
  h.record_length = r.read<std::uint16_t>(105, LE);
  if (h.record_length < h.base_size)
    throw Error("point record length " + std::to_string(h.record_length) + " is smaller than the " +
                    std::to_string(h.base_size) + " bytes of point format " + std::to_string(h.format),
                r.source());

  // 1.4 moved the count to 64 bits; the legacy field is 0 when the count does
  // not fit or the format is 6+, and some writers leave the 64-bit one 0.
  h.count = r.read<std::uint32_t>(107, LE);
  if (h.minor >= 4) {
    const auto count64 = r.read<std::uint64_t>(247, LE);
    if (count64 != 0) h.count = count64;
  }

  for (int k = 0; k < 3; ++k) {
    h.scale[k] = r.read<double>(131 + 8 * k, LE);
    h.offset[k] = r.read<double>(155 + 8 * k, LE);
    h.max[k] = r.read<double>(179 + 16 * k, LE);  // stored max x, min x, max y, min y, ...
    h.min[k] = r.read<double>(187 + 16 * k, LE);
  }
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(h.scale[k]) || h.scale[k] == 0.0 || !std::isfinite(h.offset[k]))
      throw Error("bad coordinate scale/offset in header (scale " + triple(h.scale) + ", offset " +
                      triple(h.offset) + ")",
                  r.source());

  const std::size_t avail = r.size() - h.point_offset;
  if (h.count > avail / h.record_length)
    throw Error("header says " + std::to_string(h.count) + " points of " + std::to_string(h.record_length) +
                    " bytes at offset " + std::to_string(h.point_offset) + ", file has " + std::to_string(r.size()) +
                    " bytes",
                r.source());
  return h;
}

// One scalar field of the "Extra Bytes" VLR (LASF_Spec, record 4).
struct ExtraBytesField {
  std::string name;
  std::size_t at = 0;  // byte offset inside the point record
  int type = 0;        // 1..10: uchar char ushort short ulong long ulonglong longlong float double
  double scale = 1.0;
  double offset = 0.0;
  bool has_no_data = false;
  std::array<char, 8> no_data{};  // raw 8 bytes: u64, i64 or double depending on the type
};

constexpr std::array<std::size_t, 11> kExtraTypeSize = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};

std::vector<ExtraBytesField> parse_extra_bytes(const ByteReader& r, const Header& h, std::size_t body,
                                               std::size_t length) {
  if (length % kExtraBytesDescSize != 0)
    throw Error("extra-bytes VLR is " + std::to_string(length) + " bytes, not a multiple of the 192-byte descriptor",
                r.source());
  std::vector<ExtraBytesField> fields;
  std::size_t at = h.base_size;  // extra bytes follow the format's standard fields
  for (std::size_t k = 0; k < length / kExtraBytesDescSize; ++k) {
    const std::size_t d = body + k * kExtraBytesDescSize;
    const int type = r.read<std::uint8_t>(d + 2);
    const int options = r.read<std::uint8_t>(d + 3);
    std::string name = trimmed(r.bytes(d + 4, 32));
    if (name.empty()) name = "extra_bytes_" + std::to_string(k);
    if (type > 30)
      throw Error("extra-bytes field '" + name + "' has unknown data type " + std::to_string(type), r.source());
    // Type 0 is opaque bytes whose count is the options byte; 11-30 are the
    // 2- and 3-element arrays of LAS 1.4 R13 (deprecated, still written).
    const int elem = type == 0 ? 0 : (type - 1) % 10 + 1;
    const std::size_t n_elem = type == 0 ? 1 : static_cast<std::size_t>((type - 1) / 10 + 1);
    const std::size_t elem_size = type == 0 ? static_cast<std::size_t>(options) : kExtraTypeSize[elem];
    if (at + n_elem * elem_size > h.record_length)
      throw Error("extra-bytes field '" + name + "' (bytes " + std::to_string(at) + ".." +
                      std::to_string(at + n_elem * elem_size) + " of each record) runs past the " +
                      std::to_string(h.record_length) + "-byte point record",
                  r.source());
    if (type != 0) {
      for (std::size_t j = 0; j < n_elem; ++j) {
        ExtraBytesField f;
        f.name = n_elem == 1 ? name : name + "_" + std::to_string(j);
        f.at = at + j * elem_size;
        f.type = elem;
        if (options & 0x08) f.scale = r.read<double>(d + 112 + 8 * j, LE);
        if (options & 0x10) f.offset = r.read<double>(d + 136 + 8 * j, LE);
        f.has_no_data = options & 0x01;
        const std::string_view nd = r.bytes(d + 40 + 8 * j, 8);
        std::copy(nd.begin(), nd.end(), f.no_data.begin());
        fields.push_back(std::move(f));
      }
    }
    at += n_elem * elem_size;
  }
  return fields;
}

// Walks the VLRs (which lie between the header and the point data) and returns
// the extra-bytes fields, if the file describes any.
std::vector<ExtraBytesField> read_vlrs(const ByteReader& r, const Header& h) {
  std::vector<ExtraBytesField> fields;
  bool seen_extra_bytes = false;
  std::size_t pos = h.header_size;
  for (std::uint32_t i = 0; i < h.vlr_count; ++i) {
    const auto past = [&] {
      return Error("variable length record " + std::to_string(i + 1) + " of " + std::to_string(h.vlr_count) +
                       " runs past the start of point data at offset " + std::to_string(h.point_offset),
                   r.source());
    };
    if (kVlrHeaderSize > h.point_offset - pos) throw past();
    const std::string user_id = trimmed(r.bytes(pos + 2, 16, "VLR header"));
    const auto record_id = r.read<std::uint16_t>(pos + 18, LE, "VLR header");
    const std::size_t length = r.read<std::uint16_t>(pos + 20, LE, "VLR header");
    const std::size_t body = pos + kVlrHeaderSize;
    if (length > h.point_offset - body) throw past();
    if (user_id == "LASF_Spec" && record_id == 4 && !seen_extra_bytes) {
      fields = parse_extra_bytes(r, h, body, length);
      seen_extra_bytes = true;
    }
    pos = body + length;
  }
  return fields;
}

// Column pass over one extra-bytes field; a value equal to the field's
// no_data becomes NaN (lidR writes DBL_MAX for "no tree").
template <class T>
void decode_extra(const char* block, std::size_t n, std::size_t stride, const ExtraBytesField& f,
                  std::vector<double>& out) {
  // no_data is stored widened to 8 bytes: u64, i64 or double.
  using Wide = std::conditional_t<std::is_floating_point_v<T>, double,
                                  std::conditional_t<std::is_signed_v<T>, std::int64_t, std::uint64_t>>;
  const Wide no_data = ByteReader::load<Wide>(f.no_data.data(), LE);
  out.resize(n);
  const char* p = block + f.at;
  for (std::size_t i = 0; i < n; ++i, p += stride) {
    const T v = ByteReader::load<T>(p, LE);
    out[i] = (f.has_no_data && static_cast<Wide>(v) == no_data) ? std::numeric_limits<double>::quiet_NaN()
                                                                 : static_cast<double>(v) * f.scale + f.offset;
  }
}

void decode_extra_field(const char* block, std::size_t n, std::size_t stride, const ExtraBytesField& f,
                        std::vector<double>& out) {
  switch (f.type) {
    case 1: return decode_extra<std::uint8_t>(block, n, stride, f, out);
    case 2: return decode_extra<std::int8_t>(block, n, stride, f, out);
    case 3: return decode_extra<std::uint16_t>(block, n, stride, f, out);
    case 4: return decode_extra<std::int16_t>(block, n, stride, f, out);
    case 5: return decode_extra<std::uint32_t>(block, n, stride, f, out);
    case 6: return decode_extra<std::int32_t>(block, n, stride, f, out);
    case 7: return decode_extra<std::uint64_t>(block, n, stride, f, out);
    case 8: return decode_extra<std::int64_t>(block, n, stride, f, out);
    case 9: return decode_extra<float>(block, n, stride, f, out);
    case 10: return decode_extra<double>(block, n, stride, f, out);
    default: break;  // parse_extra_bytes only yields 1..10
  }
}

struct StandardColumns {
  std::vector<double> classification, return_number, number_of_returns, scan_angle, user_data, point_source_id;
  std::vector<double> gps, red, green, blue, nir;
};

// The standard fields of every record, specialised per format so the loop
// body has no format branches. `block` has been bounds-checked as a whole.
template <int F>
void decode_points(const char* block, std::size_t n, const Header& h, PointCloud& cloud, StandardColumns& c) {
  constexpr bool legacy = F < 6;  // formats 0-5 share the 20-byte core of format 0
  constexpr bool has_gps = F != 0 && F != 2;
  constexpr std::size_t gps_at = legacy ? 20 : 22;
  constexpr bool has_rgb = F == 2 || F == 3 || F == 7 || F == 8;
  constexpr std::size_t rgb_at = F == 2 ? 20 : F == 3 ? 28 : 30;
  constexpr bool has_nir = F == 8;

  cloud.xyz.resize(n);
  cloud.intensity.resize(n);
  for (auto* v : {&c.classification, &c.return_number, &c.number_of_returns, &c.scan_angle, &c.user_data,
                  &c.point_source_id})
    v->resize(n);
  if constexpr (has_gps) c.gps.resize(n);
  if constexpr (has_rgb) {
    c.red.resize(n);
    c.green.resize(n);
    c.blue.resize(n);
  }
  if constexpr (has_nir) c.nir.resize(n);

  const std::size_t stride = h.record_length;
  const char* p = block;
  for (std::size_t i = 0; i < n; ++i, p += stride) {
    const auto X = ByteReader::load<std::int32_t>(p, LE);
    const auto Y = ByteReader::load<std::int32_t>(p + 4, LE);
    const auto Z = ByteReader::load<std::int32_t>(p + 8, LE);
    cloud.xyz[i] = {X * h.scale[0] + h.offset[0], Y * h.scale[1] + h.offset[1], Z * h.scale[2] + h.offset[2]};
    cloud.intensity[i] = ByteReader::load<std::uint16_t>(p + 12, LE);
    const auto returns = ByteReader::load<std::uint8_t>(p + 14, LE);
    if constexpr (legacy) {
      // Byte 14: return number bits 0-2, number of returns bits 3-5; byte 15:
      // classification bits 0-4 (bits 5-7 are the synthetic/key-point/withheld flags).
      c.return_number[i] = returns & 0x07;
      c.number_of_returns[i] = (returns >> 3) & 0x07;
      c.classification[i] = ByteReader::load<std::uint8_t>(p + 15, LE) & 0x1F;
      c.scan_angle[i] = ByteReader::load<std::int8_t>(p + 16, LE);  // scan angle rank, whole degrees
      c.user_data[i] = ByteReader::load<std::uint8_t>(p + 17, LE);
      c.point_source_id[i] = ByteReader::load<std::uint16_t>(p + 18, LE);
    } else {
      // Formats 6-10: 4-bit return fields, flags in byte 15, full-byte class.
      c.return_number[i] = returns & 0x0F;
      c.number_of_returns[i] = returns >> 4;
      c.classification[i] = ByteReader::load<std::uint8_t>(p + 16, LE);
      c.user_data[i] = ByteReader::load<std::uint8_t>(p + 17, LE);
      c.scan_angle[i] = ByteReader::load<std::int16_t>(p + 18, LE) * 0.006;  // 0.006 degree units
      c.point_source_id[i] = ByteReader::load<std::uint16_t>(p + 20, LE);
    }
    if constexpr (has_gps) c.gps[i] = ByteReader::load<double>(p + gps_at, LE);
    if constexpr (has_rgb) {
      c.red[i] = ByteReader::load<std::uint16_t>(p + rgb_at, LE);
      c.green[i] = ByteReader::load<std::uint16_t>(p + rgb_at + 2, LE);
      c.blue[i] = ByteReader::load<std::uint16_t>(p + rgb_at + 4, LE);
    }
    if constexpr (has_nir) c.nir[i] = ByteReader::load<std::uint16_t>(p + 36, LE);
  }
}

}  // namespace

CloudFile read_las_memory(std::string_view data, const std::string& source) {
  const ByteReader r(data, source);
  const Header h = read_header(r);
  const std::vector<ExtraBytesField> fields = read_vlrs(r, h);

  // read_header checked count * record_length fits after point_offset, so
  // this cannot overflow; one check here covers every load below.
  const auto n = static_cast<std::size_t>(h.count);
  const std::string_view block_bytes = r.bytes(h.point_offset, n * h.record_length, "LAS point data");
  const char* block = block_bytes.data();

  CloudFile out;
  PointCloud& cloud = out.cloud;
  StandardColumns c;
  switch (h.format) {
    case 0: decode_points<0>(block, n, h, cloud, c); break;
    case 1: decode_points<1>(block, n, h, cloud, c); break;
    case 2: decode_points<2>(block, n, h, cloud, c); break;
    case 3: decode_points<3>(block, n, h, cloud, c); break;
    case 6: decode_points<6>(block, n, h, cloud, c); break;
    case 7: decode_points<7>(block, n, h, cloud, c); break;
    case 8: decode_points<8>(block, n, h, cloud, c); break;
    default: break;  // read_header rejected the rest
  }

  // GPS time (week seconds or adjusted standard GPS time) is large; the
  // smallest becomes the stamp so float offsets stay sub-millisecond over an hour.
  if (!c.gps.empty()) {
    double t0 = std::numeric_limits<double>::infinity();
    for (double g : c.gps)
      if (g < t0) t0 = g;  // NaN never compares less
    if (!std::isfinite(t0)) t0 = 0.0;
    cloud.stamp = t0;
    cloud.time.resize(n);
    for (std::size_t i = 0; i < n; ++i) cloud.time[i] = static_cast<float>(c.gps[i] - t0);
  }

  const bool rgb = h.format == 2 || h.format == 3 || h.format == 7 || h.format == 8;
  auto add = [&](std::string name, std::vector<double>& values, bool present = true) {
    if (present) cloud.extras.push_back({std::move(name), std::move(values)});
  };
  add("classification", c.classification);
  add("return_number", c.return_number);
  add("number_of_returns", c.number_of_returns);
  add("scan_angle", c.scan_angle);
  add("user_data", c.user_data);
  add("point_source_id", c.point_source_id);
  add("red", c.red, rgb);
  add("green", c.green, rgb);
  add("blue", c.blue, rgb);
  add("nir", c.nir, h.format == 8);

  std::string extra_names;
  for (const ExtraBytesField& f : fields) {
    // A file's own name wins unless it would shadow a standard field or an earlier extra.
    std::string name = f.name;
    for (int k = 2; cloud.extra(name) || name == "x" || name == "y" || name == "z" || name == "intensity" ||
                    name == "time" || name == "ring" || name == "label";
         ++k)
      name = f.name + "_" + std::to_string(k);
    std::vector<double> values;
    decode_extra_field(block, n, h.record_length, f, values);
    extra_names += (extra_names.empty() ? "" : " ") + name;
    cloud.extras.push_back({std::move(name), std::move(values)});
  }
  cloud.check_consistent(source);

  const std::string version = std::to_string(h.major) + "." + std::to_string(h.minor);
  out.format = "LAS " + version + " point format " + std::to_string(h.format);
  auto& hdr = out.header;
  hdr.emplace_back("version", version);
  hdr.emplace_back("system_identifier", h.system_id);
  hdr.emplace_back("generating_software", h.software);
  hdr.emplace_back("vlrs", std::to_string(h.vlr_count));
  hdr.emplace_back("point_format", std::to_string(h.format));
  hdr.emplace_back("record_length", std::to_string(h.record_length));
  hdr.emplace_back("points", std::to_string(h.count));
  hdr.emplace_back("scale", triple(h.scale));
  hdr.emplace_back("offset", triple(h.offset));
  hdr.emplace_back("min", triple(h.min));
  hdr.emplace_back("max", triple(h.max));
  if (!extra_names.empty()) hdr.emplace_back("extra_bytes", extra_names);
  return out;
}

CloudFile read_las(const std::string& path) {
  const std::string data = read_file(path);
  return read_las_memory(data, path);
}

}  // namespace sylva::io
