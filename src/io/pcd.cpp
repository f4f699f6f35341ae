// PCL's PCD format: header lines, then ascii / binary (AoS) / binary_compressed
// (LZF over an SoA layout) point data. See pcd.hpp for the field mapping.
//
// sylva's extension, readable by any PCD reader because it is a comment: the
// writer stores PointCloud::time as the float field "time" (seconds relative to
// stamp) and, when stamp != 0, adds the header line
//     # sylva stamp <seconds, shortest round-trip decimal>
// The reader takes that value as the cloud's stamp when the time field is "t" or
// "time" (or there is none); a "timestamp" field is absolute, so there the stamp
// is still its smallest value. The stamp also appears in CloudFile::header.
#include "sylva/io/pcd.hpp"

#include "sylva/io/point_fields.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {
namespace {

constexpr std::size_t kSizeMax = std::numeric_limits<std::size_t>::max();

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  // bytes from the start of an AoS record
};

struct Header {
  std::string version;
  std::vector<Field> fields;
  std::size_t width = 0, height = 0, points = 0;
  std::string viewpoint = "0 0 0 1 0 0 0";  // PCL's default when the line is absent
  std::string data;
  std::optional<double> stamp;  // from "# sylva stamp"
  std::size_t record_size = 0;
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t data_line = 0;    // number of that line, for ascii error messages
};

// One value column: element `elem` of field `field`, one double per point.
struct Column {
  std::size_t field = 0;
  std::size_t elem = 0;
  std::vector<double> values;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// The line starting at pos without its "\n" or "\r\n"; advances pos past it.
std::string_view next_line(std::string_view data, std::size_t& pos) {
  const std::size_t nl = data.find('\n', pos);
  std::string_view line = data.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
  pos = nl == std::string_view::npos ? data.size() : nl + 1;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// Whole-token parse; from_chars rejects a leading '+', which some writers emit.
template <class T>
bool parse_number(std::string_view tok, T& v) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-') tok.remove_prefix(1);
  const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return ec == std::errc() && p == tok.data() + tok.size();
}

// A token quoted for an error message, cut short so binary junk stays readable.
std::string quoted(std::string_view s) {
  std::string out = "'" + std::string(s.substr(0, 40));
  return out + (s.size() > 40 ? "...'" : "'");
}

template <class T>
std::string num(T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Integral values as integers ("4000000000", not "4e+09"), others shortest.
std::string value_text(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e18) return std::to_string(static_cast<long long>(v));
  return num(v);
}

template <class T>
void append_num(std::string& out, T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// ---- header ---------------------------------------------------------------

enum Key { kVersion, kFields, kSize, kType, kCount, kWidth, kHeight, kViewpoint, kPoints, kData, kNumKeys };
constexpr std::array<std::string_view, kNumKeys> kKeys = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                          "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
using Values = std::vector<std::string_view>;

void parse_comment(std::string_view line, Header& h, const std::string& src) {
  std::string_view rest = trim(line.substr(1));
  constexpr std::string_view tag = "sylva stamp";
  if (rest.substr(0, tag.size()) != tag || (rest.size() > tag.size() && !is_space(rest[tag.size()]))) return;
  double stamp = 0.0;
  if (!parse_number(trim(rest.substr(tag.size())), stamp))
    throw Error("PCD header: bad '# sylva stamp' comment " + quoted(line) + ", expected a number", src);
  h.stamp = stamp;
}

std::size_t header_uint(std::string_view tok, const std::string& what, const std::string& src) {
  std::size_t v = 0;
  if (!parse_number(tok, v))
    throw Error("PCD header: " + what + " is " + quoted(tok) + ", expected a non-negative integer", src);
  return v;
}

std::string_view single(const Values& v, Key k, const std::string& src) {
  if (v.size() != 1)
    throw Error("PCD header: " + std::string(kKeys[k]) + " needs one value, has " + std::to_string(v.size()), src);
  return v[0];
}

std::vector<Field> parse_fields(const std::array<std::optional<Values>, kNumKeys>& lines, std::size_t& record,
                                const std::string& src) {
  const Values& names = *lines[kFields];
  if (names.empty()) throw Error("PCD header: FIELDS lists no fields", src);
  auto check_len = [&](Key k) {
    if (lines[k] && lines[k]->size() != names.size())
      throw Error("PCD header: " + std::string(kKeys[k]) + " has " + std::to_string(lines[k]->size()) +
                      " values for " + std::to_string(names.size()) + " FIELDS",
                  src);
  };
  check_len(kSize);
  check_len(kType);
  check_len(kCount);

  std::vector<Field> fields;
  record = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Field f;
    f.name = std::string(names[i]);
    const std::string which = "field '" + f.name + "'";
    const std::string_view size_tok = (*lines[kSize])[i];
    if (!parse_number(size_tok, f.size) || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8))
      throw Error("PCD header: SIZE of " + which + " is " + quoted(size_tok) + ", expected 1, 2, 4 or 8", src);
    const std::string_view type_tok = (*lines[kType])[i];
    if (type_tok.size() != 1 || (type_tok[0] != 'I' && type_tok[0] != 'U' && type_tok[0] != 'F'))
      throw Error("PCD header: TYPE of " + which + " is " + quoted(type_tok) + ", expected I, U or F", src);
    f.type = type_tok[0];
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      throw Error("PCD header: " + which + " has TYPE F with SIZE " + std::to_string(f.size) +
                      " (floats are SIZE 4 or 8)",
                  src);
    if (lines[kCount]) {
      const std::string_view count_tok = (*lines[kCount])[i];
      if (!parse_number(count_tok, f.count) || f.count == 0)
        throw Error("PCD header: COUNT of " + which + " is " + quoted(count_tok) + ", expected a positive integer",
                    src);
    }
    if (f.count > (kSizeMax - record) / f.size)
      throw Error("PCD header: COUNT of " + which + " makes the point record size overflow", src);
    if (f.name != "_")  // "_" marks padding and may repeat
      for (const Field& g : fields)
        if (g.name == f.name) throw Error("PCD header: " + which + " appears twice in FIELDS", src);
    f.offset = record;
    record += f.size * f.count;
    fields.push_back(std::move(f));
  }
  return fields;
}

Header parse_header(std::string_view data, const std::string& src) {
  Header h;
  std::array<std::optional<Values>, kNumKeys> lines;
  std::size_t pos = 0, line_no = 0;
  Values tok;
  while (pos < data.size() && !lines[kData]) {
    const std::string_view line = trim(next_line(data, pos));
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      parse_comment(line, h, src);
      continue;
    }
    split_whitespace(line, tok);
    const auto it = std::find(kKeys.begin(), kKeys.end(), tok.front());
    if (it == kKeys.end()) throw Error("unknown PCD header line " + quoted(line) + " (not a PCD file?)", src);
    const auto k = static_cast<std::size_t>(it - kKeys.begin());
    if (lines[k]) throw Error("PCD header has two " + std::string(kKeys[k]) + " lines", src);
    lines[k] = Values(tok.begin() + 1, tok.end());
  }
  h.data_offset = pos;
  h.data_line = line_no;

  for (Key k : {kVersion, kFields, kSize, kType, kWidth, kHeight, kPoints, kData})
    if (!lines[k]) throw Error("PCD header has no " + std::string(kKeys[k]) + " line", src);

  h.version = std::string(single(*lines[kVersion], kVersion, src));
  h.fields = parse_fields(lines, h.record_size, src);
  h.width = header_uint(single(*lines[kWidth], kWidth, src), "WIDTH", src);
  h.height = header_uint(single(*lines[kHeight], kHeight, src), "HEIGHT", src);
  h.points = header_uint(single(*lines[kPoints], kPoints, src), "POINTS", src);
  if (lines[kViewpoint]) {
    const Values& v = *lines[kViewpoint];
    double d = 0.0;
    if (v.size() != 7 || !std::all_of(v.begin(), v.end(), [&](std::string_view t) { return parse_number(t, d); }))
      throw Error("PCD header: VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)", src);
    h.viewpoint.clear();
    for (std::string_view t : v) {
      if (!h.viewpoint.empty()) h.viewpoint += ' ';
      h.viewpoint += t;
    }
  }
  h.data = std::string(single(*lines[kData], kData, src));
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw Error("PCD header: unknown DATA kind " + quoted(h.data) + " (expected ascii, binary or binary_compressed)",
                src);
  // Compare by division so a huge WIDTH x HEIGHT cannot wrap around to POINTS.
  const bool product_ok = h.height == 0 ? h.points == 0 : (h.points % h.height == 0 && h.points / h.height == h.width);
  if (!product_ok)
    throw Error("PCD header: POINTS " + std::to_string(h.points) + " differs from WIDTH x HEIGHT = " +
                    std::to_string(h.width) + " x " + std::to_string(h.height),
                src);
  return h;
}

std::size_t data_bytes(const Header& h, const std::string& src) {
  if (h.record_size != 0 && h.points > kSizeMax / h.record_size)
    throw Error("PCD header: POINTS x point record size overflows", src);
  return h.points * h.record_size;
}

// ---- point data -----------------------------------------------------------

std::vector<Column> make_columns(const Header& h) {
  std::vector<Column> cols;
  for (std::size_t f = 0; f < h.fields.size(); ++f)
    if (h.fields[f].name != "_")
      for (std::size_t e = 0; e < h.fields[f].count; ++e) cols.push_back({f, e, {}});
  return cols;
}

double load_value(const char* p, char type, std::size_t size) {
  constexpr Endian le = Endian::Little;
  if (type == 'F') return size == 4 ? ByteReader::load<float>(p, le) : ByteReader::load<double>(p, le);
  if (type == 'U') {
    switch (size) {
      case 1: return ByteReader::load<std::uint8_t>(p, le);
      case 2: return ByteReader::load<std::uint16_t>(p, le);
      case 4: return ByteReader::load<std::uint32_t>(p, le);
      default: return static_cast<double>(ByteReader::load<std::uint64_t>(p, le));
    }
  }
  switch (size) {
    case 1: return ByteReader::load<std::int8_t>(p, le);
    case 2: return ByteReader::load<std::int16_t>(p, le);
    case 4: return ByteReader::load<std::int32_t>(p, le);
    default: return static_cast<double>(ByteReader::load<std::int64_t>(p, le));
  }
}

// `block` holds data_bytes(h) bytes (checked by the caller): AoS records
// (binary) or, when soa, each field's values for all points in turn (binary_compressed).
void extract(const char* block, const Header& h, bool soa, std::vector<Column>& cols) {
  for (Column& c : cols) {
    const Field& f = h.fields[c.field];
    const std::size_t start = (soa ? h.points * f.offset : f.offset) + c.elem * f.size;
    const std::size_t stride = soa ? f.size * f.count : h.record_size;
    c.values.resize(h.points);
    for (std::size_t i = 0; i < h.points; ++i) c.values[i] = load_value(block + start + i * stride, f.type, f.size);
  }
}

double ascii_value(std::string_view tok, const Field& f, std::size_t line_no, const std::string& src) {
  // Integers first so 64-bit values are not rounded through a double parse.
  if (f.type == 'U') {
    std::uint64_t u = 0;
    if (parse_number(tok, u)) return static_cast<double>(u);
  } else if (f.type == 'I') {
    std::int64_t i = 0;
    if (parse_number(tok, i)) return static_cast<double>(i);
  }
  double d = 0.0;
  if (!parse_number(tok, d))
    throw Error("ascii line " + std::to_string(line_no) + ": value " + quoted(tok) + " of field '" + f.name +
                    "' is not a number",
                src);
  // Round to float like a binary F4 file would store it, so both encodings read alike.
  return f.type == 'F' && f.size == 4 ? static_cast<double>(static_cast<float>(d)) : d;
}

void read_ascii(std::string_view data, const Header& h, std::vector<Column>& cols, const std::string& src) {
  std::size_t per_point = 0;
  for (const Field& f : h.fields) per_point += f.count;
  // POINTS may lie; never reserve more than the remaining bytes could hold.
  const std::size_t room = (data.size() - h.data_offset) / 2 + 1;
  for (Column& c : cols) c.values.reserve(std::min(h.points, room));

  std::size_t pos = h.data_offset, line_no = h.data_line, read = 0;
  std::vector<std::string_view> tok;
  while (read < h.points) {
    if (pos >= data.size())
      throw Error("ascii data has " + std::to_string(read) + " points, POINTS says " + std::to_string(h.points), src);
    split_whitespace(next_line(data, pos), tok);
    ++line_no;
    if (tok.empty()) continue;
    if (tok.size() != per_point)
      throw Error("ascii line " + std::to_string(line_no) + " has " + std::to_string(tok.size()) +
                      " values, FIELDS and COUNT give " + std::to_string(per_point),
                  src);
    std::size_t t = 0, c = 0;
    for (const Field& f : h.fields) {
      if (f.name == "_") {
        t += f.count;
        continue;
      }
      for (std::size_t e = 0; e < f.count; ++e) cols[c++].values.push_back(ascii_value(tok[t++], f, line_no, src));
    }
    ++read;
  }
}

// Never writes past `out_size` bytes of output nor reads past `in`; see the
// LZF format (liblzf lzf_d.c) for the control byte layout.
std::string lzf_decompress(std::string_view in, std::size_t out_size, const std::string& src) {
  // A 3-byte back-reference yields at most 264 bytes: anything above 88x is a
  // lie, rejected before allocating what a hostile header asks for.
  if (out_size / 88 > in.size())
    throw Error("LZF: " + std::to_string(in.size()) + " compressed bytes cannot decompress to " +
                    std::to_string(out_size),
                src);
  std::string out(out_size, '\0');
  auto byte = [&](std::size_t i) { return static_cast<unsigned char>(in[i]); };
  auto too_long = [&]() {
    return Error("LZF: decompressed size exceeds the header's " + std::to_string(out_size) + " bytes", src);
  };
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    const std::size_t at = ip;
    const unsigned ctrl = byte(ip++);
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (len > in.size() - ip)
        throw Error("LZF: literal run of " + std::to_string(len) + " bytes at compressed offset " +
                        std::to_string(at) + " runs past the end of the compressed data",
                    src);
      if (len > out_size - op) throw too_long();
      std::memcpy(out.data() + op, in.data() + ip, len);
      ip += len;
      op += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7 && ip < in.size()) len += byte(ip++);
      if (ip >= in.size())
        throw Error("LZF: back-reference at compressed offset " + std::to_string(at) + " is cut off", src);
      const std::size_t dist = ((ctrl & 0x1fu) << 8) + byte(ip++) + 1;
      len += 2;
      if (dist > op)
        throw Error("LZF: back-reference at compressed offset " + std::to_string(at) + " reaches " +
                        std::to_string(dist) + " bytes back, before the start of the output (" +
                        std::to_string(op) + " bytes decoded)",
                    src);
      if (len > out_size - op) throw too_long();
      // Byte by byte: with dist < len the copy reads bytes it has just written (a run).
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - dist];
    }
  }
  if (op != out_size)
    throw Error("LZF: decompressed size " + std::to_string(op) + " differs from the header's " +
                    std::to_string(out_size),
                src);
  return out;
}

// binary_compressed: uint32 compressed size, uint32 uncompressed size, LZF data of an SoA layout.
void read_compressed(const ByteReader& r, const Header& h, std::vector<Column>& cols) {
  const std::string& src = r.source();
  const std::size_t expected = data_bytes(h, src);
  if (expected == 0 && h.data_offset == r.size()) return;  // an empty cloud may stop after the DATA line
  const auto packed = r.read<std::uint32_t>(h.data_offset, Endian::Little, "binary_compressed compressed size");
  const auto unpacked = r.read<std::uint32_t>(h.data_offset + 4, Endian::Little, "binary_compressed size");
  if (unpacked != expected)
    throw Error("binary_compressed: uncompressed size " + std::to_string(unpacked) +
                    " differs from POINTS x point size = " + std::to_string(expected),
                src);
  const std::size_t after = h.data_offset + 8;
  if (packed > r.size() - after)
    throw Error("binary_compressed: compressed size " + std::to_string(packed) + " runs past the end of the file (" +
                    std::to_string(r.size() - after) + " bytes follow)",
                src);
  const std::string soa = lzf_decompress(r.bytes(after, packed, "LZF data"), unpacked, src);
  extract(soa.data(), h, true, cols);
}

// Maps the columns onto PointCloud fields (pcd.hpp); the rest become extras.
// The values of a ring or label column as uint16; anything else is an error naming the point.
std::vector<std::uint16_t> to_u16(const Field& f, const std::vector<double>& values, const std::string& src) {
  std::vector<std::uint16_t> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (!(v >= 0.0 && v <= 65535.0 && v == std::floor(v)))
      throw Error("field '" + f.name + "' value " + value_text(v) + " at point " + std::to_string(i) +
                      " is not an integer in 0..65535",
                  src);
    out[i] = static_cast<std::uint16_t>(v);
  }
  return out;
}

// The roles of the columns (io/point_fields.hpp); a field of COUNT > 1 splits into extras.
std::vector<FieldRole> column_roles(const Header& h, const std::vector<Column>& cols) {
  std::vector<std::string_view> names;
  std::vector<bool> integer, float64;
  for (const Column& c : cols) {
    const Field& f = h.fields[c.field];
    names.push_back(f.count == 1 ? std::string_view(f.name) : std::string_view("_"));  // "_" matches no rule
    integer.push_back(f.type != 'F');
    float64.push_back(f.type == 'F' && f.size == 8);
  }
  return field_roles(names, integer, float64);
}

PointCloud build_cloud(const Header& h, std::vector<Column>& cols, const std::string& src) {
  const std::size_t n = h.points;
  const std::vector<FieldRole> roles = column_roles(h, cols);
  PointCloud cloud;
  cloud.stamp = h.stamp.value_or(0.0);
  cloud.xyz.resize(n);
  std::array<bool, 3> axis{};
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const Field& f = h.fields[cols[c].field];
    std::vector<double>& v = cols[c].values;
    switch (roles[c]) {
      case FieldRole::X: case FieldRole::Y: case FieldRole::Z: {
        const int a = int(roles[c]) - int(FieldRole::X);
        if (axis[std::size_t(a)]) break;
        axis[std::size_t(a)] = true;
        for (std::size_t i = 0; i < n; ++i) cloud.xyz[i][a] = v[i];
        continue;
      }
      case FieldRole::Intensity: cloud.intensity.assign(v.begin(), v.end()); continue;
      case FieldRole::TimeNs: cloud.time.resize(n); for (std::size_t i = 0; i < n; ++i) cloud.time[i] = float(v[i] * 1e-9); continue;
      case FieldRole::TimeRel: cloud.time.assign(v.begin(), v.end()); continue;
      case FieldRole::TimeAbs: set_absolute_times(cloud, v, std::nullopt); continue;  // stamp: the earliest
      case FieldRole::Ring: cloud.ring = to_u16(f, v, src); continue;
      case FieldRole::Label: cloud.label = to_u16(f, v, src); continue;
      case FieldRole::Extra: break;
    }
    std::string name = f.count == 1 ? f.name : f.name + "_" + std::to_string(cols[c].elem);
    if (cloud.extra(name))
      throw Error("field '" + name + "' appears twice (a COUNT > 1 field 'a' splits into a_0, a_1, ...)", src);
    cloud.extras.push_back({std::move(name), std::move(v)});
  }
  for (int a = 0; a < 3; ++a) {
    if (axis[std::size_t(a)]) continue;
    const std::string name(1, "xyz"[a]);
    for (const Field& f : h.fields)
      if (f.name == name) throw Error("field '" + name + "' has COUNT " + std::to_string(f.count) + ", expected 1", src);
    throw Error("PCD has no '" + name + "' field (sylva needs x y z)", src);
  }
  cloud.check_consistent(src);
  return cloud;
}

std::vector<std::pair<std::string, std::string>> header_facts(const Header& h) {
  std::string fields;
  for (const Field& f : h.fields) {
    if (!fields.empty()) fields += ", ";
    fields += f.name + " " + f.type + std::to_string(f.size);
    if (f.count != 1) {  // appended in steps: g++ 12 warns falsely (-Wrestrict) on "[" + string
      fields += '[';
      fields += std::to_string(f.count);
      fields += ']';
    }
  }
  std::vector<std::pair<std::string, std::string>> facts = {
      {"version", h.version},
      {"fields", fields},
      {"width", std::to_string(h.width)},
      {"height", std::to_string(h.height)},
      {"viewpoint", h.viewpoint},
      {"points", std::to_string(h.points)},
      {"data", h.data},
  };
  if (h.stamp) facts.emplace_back("stamp", num(*h.stamp));
  return facts;
}

// ---- writer ---------------------------------------------------------------

void check_extra_name(const std::string& name, const PointCloud& cloud, const std::string& path) {
  static const std::array<std::string_view, 10> reserved = {"x",    "y", "z",         "intensity", "time",
                                                            "t",    "timestamp", "ring", "label", "_"};
  if (name.empty()) throw Error("cannot write an extra field with an empty name to PCD", path);
  for (char c : name)
    if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f)
      throw Error("extra field '" + name + "' has whitespace or control characters in its name; PCD cannot store it",
                  path);
  if (std::find(reserved.begin(), reserved.end(), name) != reserved.end())
    throw Error("extra field '" + name + "' would be read back as a standard PCD field; rename it", path);
  std::size_t same = 0;
  for (const ExtraField& e : cloud.extras) same += e.name == name ? 1 : 0;
  if (same > 1) throw Error("extra field '" + name + "' appears twice", path);
}

}  // namespace

CloudFile read_pcd_memory(std::string_view data, const std::string& source) {
  const Header h = parse_header(data, source);
  std::vector<Column> cols = make_columns(h);
  const ByteReader r(data, source);
  if (h.data == "ascii") {
    read_ascii(data, h, cols, source);
  } else if (h.data == "binary") {
    const std::size_t bytes = data_bytes(h, source);
    r.require(h.data_offset, bytes, "binary point data");
    extract(data.data() + h.data_offset, h, false, cols);
  } else {
    read_compressed(r, h, cols);
  }

  CloudFile file;
  file.cloud = build_cloud(h, cols, source);
  // PCL's own files say "VERSION .7"; the format string uses the usual spelling.
  file.format = "PCD " + (h.version.front() == '.' ? "0" + h.version : h.version) + " " + h.data;
  file.header = header_facts(h);
  return file;
}

CloudFile read_pcd(const std::string& path) { return read_pcd_memory(read_file(path), path); }

void write_pcd(const std::string& path, const PointCloud& cloud, PcdData data) {
  cloud.check_consistent(path);
  for (const ExtraField& e : cloud.extras) check_extra_name(e.name, cloud, path);

  const bool wide = needs_double_xyz(cloud);
  std::string fields = "x y z", sizes = wide ? "8 8 8" : "4 4 4", types = "F F F", counts = "1 1 1";
  auto add = [&](const std::string& name, char size, char type) {
    fields += " " + name;
    sizes += std::string(" ") + size;
    types += std::string(" ") + type;
    counts += " 1";
  };
  if (cloud.has_intensity()) add("intensity", '4', 'F');
  if (cloud.has_time()) add("time", '4', 'F');
  if (cloud.has_ring()) add("ring", '2', 'U');
  if (cloud.has_label()) add("label", '2', 'U');
  for (const ExtraField& e : cloud.extras) add(e.name, '8', 'F');

  const std::size_t n = cloud.size();
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\n";
  if (cloud.stamp != 0.0) {
    out += "# sylva stamp ";
    append_num(out, cloud.stamp);
    out += "\n";
  }
  out += "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts +
         "\nWIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA " + (data == PcdData::Ascii ? "ascii" : "binary") + "\n";

  if (data == PcdData::Ascii) {
    // Shortest round-trip decimals (to_chars): reading back gives the same bits.
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) {
        if (a) out += ' ';
        if (wide) append_num(out, cloud.xyz[i][a]);
        else append_num(out, static_cast<float>(cloud.xyz[i][a]));
      }
      auto field = [&](auto v) {
        out += ' ';
        append_num(out, v);
      };
      if (cloud.has_intensity()) field(cloud.intensity[i]);
      if (cloud.has_time()) field(cloud.time[i]);
      if (cloud.has_ring()) field(cloud.ring[i]);
      if (cloud.has_label()) field(cloud.label[i]);
      for (const ExtraField& e : cloud.extras) field(e.values[i]);
      out += '\n';
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) {
        if (wide) append(out, cloud.xyz[i][a]);
        else append(out, static_cast<float>(cloud.xyz[i][a]));
      }
      if (cloud.has_intensity()) append(out, cloud.intensity[i]);
      if (cloud.has_time()) append(out, cloud.time[i]);
      if (cloud.has_ring()) append(out, cloud.ring[i]);
      if (cloud.has_label()) append(out, cloud.label[i]);
      for (const ExtraField& e : cloud.extras) append(out, e.values[i]);
    }
  }
  write_file_atomic(path, out);
}

}  // namespace sylva::io
