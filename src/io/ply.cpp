#include "sylva/io/ply.hpp"

#include "sylva/io/point_fields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/io/text.hpp"

namespace sylva::io {
namespace {

// A float ring / label property may hold NaN: casting it is undefined (fuzz_ply, UBSan); NaN -> 0.
std::uint16_t to_u16(double v) { return std::isnan(v) ? 0 : static_cast<std::uint16_t>(std::clamp(v, 0.0, 65535.0)); }

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

struct Property {
  std::string name;
  Type type = Type::F32;
  bool is_list = false;
  Type count_type = Type::U8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

struct Header {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<Element> elements;
  std::vector<std::string> comments;
  std::size_t body_offset = 0;
  bool has_stamp = false;
  double stamp = 0.0;
};

std::size_t type_size(Type t) {
  switch (t) {
    case Type::I8:
    case Type::U8: return 1;
    case Type::I16:
    case Type::U16: return 2;
    case Type::I32:
    case Type::U32:
    case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 0;
}

bool parse_type(std::string_view s, Type& t) {
  static const std::pair<std::string_view, Type> names[] = {
      {"char", Type::I8},    {"int8", Type::I8},    {"uchar", Type::U8},    {"uint8", Type::U8},
      {"short", Type::I16},  {"int16", Type::I16},  {"ushort", Type::U16},  {"uint16", Type::U16},
      {"int", Type::I32},    {"int32", Type::I32},  {"uint", Type::U32},    {"uint32", Type::U32},
      {"float", Type::F32},  {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [n, v] : names)
    if (s == n) {
      t = v;
      return true;
    }
  return false;
}

bool is_integer_type(Type t) { return t != Type::F32 && t != Type::F64; }

double load_value(const char* p, Type t, Endian e) {
  switch (t) {
    case Type::I8: return ByteReader::load<std::int8_t>(p, e);
    case Type::U8: return ByteReader::load<std::uint8_t>(p, e);
    case Type::I16: return ByteReader::load<std::int16_t>(p, e);
    case Type::U16: return ByteReader::load<std::uint16_t>(p, e);
    case Type::I32: return ByteReader::load<std::int32_t>(p, e);
    case Type::U32: return ByteReader::load<std::uint32_t>(p, e);
    case Type::F32: return ByteReader::load<float>(p, e);
    case Type::F64: return ByteReader::load<double>(p, e);
  }
  return 0.0;
}

Header parse_header(std::string_view data, const std::string& source) {
  if (data.substr(0, 4) != "ply\n" && data.substr(0, 5) != "ply\r\n")
    throw Error("not a PLY file (missing 'ply' magic)", source);
  const std::size_t end = data.find("end_header");
  if (end == std::string_view::npos) throw Error("PLY header has no end_header", source);
  std::size_t body = end + 10;
  if (body < data.size() && data[body] == '\r') ++body;
  if (body < data.size() && data[body] == '\n') ++body;
  Header h;
  h.body_offset = body;
  bool have_format = false;
  const auto lines = split_lines(data.substr(0, end));
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const auto tok = split_whitespace(lines[li]);
    const std::string where = source + ": header line " + std::to_string(li + 1);
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") {
      const std::string text(lines[li].substr(std::min(lines[li].size(), tok[0].size() + 1)));
      h.comments.push_back(text);
      if (tok.size() == 3 && tok[0] == "comment" && tok[1] == "sylva_stamp") {
        h.stamp = parse_double(tok[2], "sylva_stamp", where);
        h.has_stamp = true;
      }
    } else if (tok[0] == "format") {
      if (tok.size() != 3) throw Error("bad format line", where);
      if (tok[1] == "ascii") h.format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian") h.format = PlyFormat::BinaryLittleEndian;
      else if (tok[1] == "binary_big_endian") h.format = PlyFormat::BinaryBigEndian;
      else throw Error("unknown PLY format '" + std::string(tok[1]) + "'", where);
      have_format = true;
    } else if (tok[0] == "element") {
      if (tok.size() != 3) throw Error("bad element line", where);
      const long long n = parse_integer(tok[2], "element count", where);
      if (n < 0) throw Error("negative element count", where);
      h.elements.push_back({std::string(tok[1]), static_cast<std::size_t>(n), {}});
    } else if (tok[0] == "property") {
      if (h.elements.empty()) throw Error("property before any element", where);
      Property p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!parse_type(tok[2], p.count_type) || !is_integer_type(p.count_type))
          throw Error("bad list count type '" + std::string(tok[2]) + "'", where);
        if (!parse_type(tok[3], p.type)) throw Error("unknown property type '" + std::string(tok[3]) + "'", where);
        p.name = tok[4];
      } else if (tok.size() == 3) {
        if (!parse_type(tok[1], p.type)) throw Error("unknown property type '" + std::string(tok[1]) + "'", where);
        p.name = tok[2];
      } else {
        throw Error("bad property line", where);
      }
      h.elements.back().props.push_back(p);
    } else {
      throw Error("unknown PLY header keyword '" + std::string(tok[0]) + "'", where);
    }
  }
  if (!have_format) throw Error("PLY header has no format line", source);
  return h;
}

// Sequential reader of the body: binary or ascii tokens, bounds-checked.
class BodyReader {
 public:
  BodyReader(std::string_view body, const Header& h, const std::string& source)
      : body_(body), ascii_(h.format == PlyFormat::Ascii),
        endian_(h.format == PlyFormat::BinaryBigEndian ? Endian::Big : Endian::Little), source_(source) {}

  double next(Type t) {
    if (ascii_) return next_token();
    const std::size_t n = type_size(t);
    if (pos_ + n > body_.size()) truncated();
    const double v = load_value(body_.data() + pos_, t, endian_);
    pos_ += n;
    return v;
  }

  void skip_list(const Property& p) {
    const double count = next(p.count_type);
    if (count < 0) throw Error("negative list length", source_);
    if (ascii_) {
      for (double i = 0; i < count; ++i) next_token();
    } else {
      const double bytes = count * static_cast<double>(type_size(p.type));
      if (static_cast<double>(pos_) + bytes > static_cast<double>(body_.size())) truncated();
      pos_ += static_cast<std::size_t>(bytes);
    }
  }

  std::size_t remaining() const { return body_.size() - pos_; }
  bool ascii() const { return ascii_; }
  Endian endian() const { return endian_; }
  const char* here() const { return body_.data() + pos_; }
  void advance(std::size_t n) { pos_ += n; }

 private:
  [[noreturn]] void truncated() const {
    throw Error("PLY body is shorter than its header says (truncated file or lying element count)", source_);
  }

  double next_token() {
    while (pos_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[pos_]))) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < body_.size() && !std::isspace(static_cast<unsigned char>(body_[pos_]))) ++pos_;
    if (pos_ == start) truncated();
    return parse_double(body_.substr(start, pos_ - start), "PLY value", source_);
  }

  std::string_view body_;
  std::size_t pos_ = 0;
  bool ascii_;
  Endian endian_;
  const std::string& source_;
};

// The vertex properties' roles (io/point_fields.hpp); list properties are skipped.
std::vector<std::optional<FieldRole>> vertex_roles(const std::vector<Property>& props) {
  std::vector<std::string_view> names;
  std::vector<bool> integer, float64;
  for (const auto& p : props) {
    names.push_back(p.name);
    integer.push_back(is_integer_type(p.type));
    float64.push_back(p.type == Type::F64);
  }
  const std::vector<FieldRole> roles = field_roles(names, integer, float64);
  std::vector<std::optional<FieldRole>> out;
  for (std::size_t k = 0; k < props.size(); ++k) out.push_back(props[k].is_list ? std::nullopt : std::optional(roles[k]));
  return out;
}

// Arrays for the fields the roles name; extra_columns[k]: property k's extra values.
void allocate_fields(PointCloud& c, const std::vector<Property>& props, const std::vector<std::optional<FieldRole>>& roles,
                     std::size_t n, std::vector<std::vector<double>*>& extra_columns) {
  c.xyz.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < props.size(); ++k) {
    if (!roles[k]) continue;
    switch (*roles[k]) {
      case FieldRole::Intensity: c.intensity.assign(n, 0.0f); break;
      case FieldRole::TimeNs:
      case FieldRole::TimeRel:
      case FieldRole::TimeAbs: c.time.assign(n, 0.0f); break;
      case FieldRole::Ring: c.ring.assign(n, 0); break;
      case FieldRole::Label: c.label.assign(n, 0); break;
      case FieldRole::Extra: c.extras.push_back({props[k].name, std::vector<double>(n, 0.0)}); break;
      default: break;
    }
  }
  extra_columns.assign(props.size(), nullptr);
  for (std::size_t k = 0, ex = 0; k < props.size(); ++k)
    if (roles[k] == FieldRole::Extra) extra_columns[k] = &c.extras[ex++].values;
}

const char* format_name(PlyFormat f) {
  switch (f) {
    case PlyFormat::Ascii: return "ascii";
    case PlyFormat::BinaryLittleEndian: return "binary_little_endian";
    case PlyFormat::BinaryBigEndian: return "binary_big_endian";
  }
  return "";
}

}  // namespace

// The vertex element's values into the cloud's fields by role.
void read_vertices(BodyReader& body, const Element& e, const std::vector<std::optional<FieldRole>>& roles, const Header& h,
                   PointCloud& c) {
  const std::size_t n = e.count;
  std::vector<std::vector<double>*> extra_columns;
  allocate_fields(c, e.props, roles, n, extra_columns);
  std::vector<double> abs_time;  // absolute "timestamp" values, made relative at the end
  if (std::find(roles.begin(), roles.end(), FieldRole::TimeAbs) != roles.end()) abs_time.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      if (!roles[k]) {
        body.skip_list(p);
        continue;
      }
      const double v = body.next(p.type);
      switch (*roles[k]) {
        case FieldRole::X: c.xyz[i].x() = v; break;
        case FieldRole::Y: c.xyz[i].y() = v; break;
        case FieldRole::Z: c.xyz[i].z() = v; break;
        case FieldRole::Intensity: c.intensity[i] = static_cast<float>(v); break;
        case FieldRole::TimeNs: c.time[i] = static_cast<float>(v * 1e-9); break;
        case FieldRole::TimeRel: c.time[i] = static_cast<float>(v); break;
        case FieldRole::TimeAbs: abs_time[i] = v; break;
        case FieldRole::Ring: c.ring[i] = to_u16(v); break;
        case FieldRole::Label: c.label[i] = to_u16(v); break;
        case FieldRole::Extra: (*extra_columns[k])[i] = v; break;
      }
    }
  }
  if (!abs_time.empty()) set_absolute_times(c, abs_time, h.has_stamp ? std::optional(h.stamp) : std::nullopt);
  else if (h.has_stamp) c.stamp = h.stamp;
}

CloudFile read_ply_memory(std::string_view data, const std::string& source) {
  const Header h = parse_header(data, source);
  BodyReader body(data.substr(h.body_offset), h, source);

  CloudFile f;
  f.format = std::string("PLY ") + format_name(h.format);
  for (const auto& e : h.elements) f.header.push_back({"element " + e.name, std::to_string(e.count)});
  for (const auto& c : h.comments) f.header.push_back({"comment", c});

  bool found_vertex = false;
  for (const auto& e : h.elements) {
    if (e.name != "vertex") {
      // Skip other elements: fixed-size ones in one step, lists item by item.
      for (std::size_t i = 0; i < e.count; ++i)
        for (const auto& p : e.props) p.is_list ? body.skip_list(p) : (void)body.next(p.type);
      continue;
    }
    if (found_vertex) throw Error("PLY file has two vertex elements", source);
    found_vertex = true;
    const std::vector<std::optional<FieldRole>> roles = vertex_roles(e.props);
    bool has_list = false;
    std::size_t stride = 0;
    for (const auto& p : e.props) has_list |= p.is_list, stride += type_size(p.type);
    for (FieldRole axis : {FieldRole::X, FieldRole::Y, FieldRole::Z})
      if (std::find(roles.begin(), roles.end(), axis) == roles.end()) throw Error("PLY vertex element lacks x, y or z", source);
    // A lying count is caught before allocating count-sized arrays.
    if (!body.ascii() && !has_list && e.count > body.remaining() / std::max<std::size_t>(stride, 1))
      throw Error("PLY header says " + std::to_string(e.count) + " vertices of " + std::to_string(stride) +
                      " bytes, but only " + std::to_string(body.remaining()) + " bytes follow the header",
                  source);
    if (body.ascii() && e.count > body.remaining() / 2)
      throw Error("PLY header says " + std::to_string(e.count) + " vertices, more than the file can hold", source);
    read_vertices(body, e, roles, h, f.cloud);
  }
  if (!found_vertex) throw Error("PLY file has no vertex element", source);
  return f;
}

CloudFile read_ply(const std::string& path) {
  const std::string data = read_file(path);
  return read_ply_memory(data, path);
}

std::string encode_ply(const PointCloud& cloud, PlyFormat format, PlyTime time) {
  const bool ns = time == PlyTime::Nanoseconds;
  if (ns)
    for (float t : cloud.time)
      if (!(t >= 0.0f && t < 4.29f)) throw Error("PLY 't' in ns needs times in [0, 4.29) s after the stamp");
  cloud.check_consistent();
  const bool wide = needs_double_xyz(cloud);
  const std::string xyz_type = wide ? "double" : "float";

  std::string out = "ply\nformat ";
  out += format_name(format);
  out += " 1.0\ncomment written by sylva " SYLVA_VERSION "\n";
  if (cloud.stamp != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "comment sylva_stamp %.9f\n", cloud.stamp);
    out += buf;
  }
  out += "element vertex " + std::to_string(cloud.size()) + "\n";
  out += "property " + xyz_type + " x\nproperty " + xyz_type + " y\nproperty " + xyz_type + " z\n";
  if (cloud.has_intensity()) out += "property float intensity\n";
  if (cloud.has_time()) out += ns ? "property uint t\n" : "property double time\n";
  if (cloud.has_ring()) out += "property ushort ring\n";
  if (cloud.has_label()) out += "property ushort label\n";
  for (const auto& e : cloud.extras) out += "property double " + e.name + "\n";
  out += "end_header\n";

  const Endian en = format == PlyFormat::BinaryBigEndian ? Endian::Big : Endian::Little;
  char buf[64];
  auto put_text = [&](double v, bool last, int digits) {
    const int len = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    out.append(buf, static_cast<std::size_t>(len));
    out += last ? '\n' : ' ';
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (format == PlyFormat::Ascii) {
      // %.9g round-trips float, %.17g double.
      const int xyz_digits = wide ? 17 : 9;
      const bool more = cloud.has_intensity() || cloud.has_time() || cloud.has_ring() || cloud.has_label() ||
                        !cloud.extras.empty();
      put_text(cloud.xyz[i].x(), false, xyz_digits);
      put_text(cloud.xyz[i].y(), false, xyz_digits);
      put_text(cloud.xyz[i].z(), !more, xyz_digits);
      std::vector<std::pair<double, int>> rest;
      if (cloud.has_intensity()) rest.push_back({cloud.intensity[i], 9});
      if (cloud.has_time()) rest.push_back({ns ? std::round(double(cloud.time[i]) * 1e9) : cloud.time[i], 17});
      if (cloud.has_ring()) rest.push_back({cloud.ring[i], 6});
      if (cloud.has_label()) rest.push_back({cloud.label[i], 6});
      for (const auto& e : cloud.extras) rest.push_back({e.values[i], 17});
      for (std::size_t k = 0; k < rest.size(); ++k) put_text(rest[k].first, k + 1 == rest.size(), rest[k].second);
    } else {
      for (int k = 0; k < 3; ++k) {
        if (wide) append(out, cloud.xyz[i][k], en);
        else append(out, static_cast<float>(cloud.xyz[i][k]), en);
      }
      if (cloud.has_intensity()) append(out, cloud.intensity[i], en);
      if (cloud.has_time()) {
        if (ns) append(out, static_cast<std::uint32_t>(std::llround(double(cloud.time[i]) * 1e9)), en);
        else append(out, static_cast<double>(cloud.time[i]), en);
      }
      if (cloud.has_ring()) append(out, cloud.ring[i], en);
      if (cloud.has_label()) append(out, cloud.label[i], en);
      for (const auto& e : cloud.extras) append(out, e.values[i], en);
    }
  }
  return out;
}

void write_ply(const std::string& path, const PointCloud& cloud, PlyFormat format, PlyTime time) {
  write_file_atomic(path, encode_ply(cloud, format, time));
}

}  // namespace sylva::io
