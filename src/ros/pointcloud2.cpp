#include "sylva/ros/pointcloud2.hpp"

#include "sylva/io/point_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/io/byte_reader.hpp"

namespace sylva::ros {
namespace {

std::size_t datatype_size(std::uint8_t t) {
  switch (t) {
    case PointField::INT8: case PointField::UINT8: return 1;
    case PointField::INT16: case PointField::UINT16: return 2;
    case PointField::INT32: case PointField::UINT32: case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

double load_as_double(const char* p, std::uint8_t type, io::Endian e) {
  using io::ByteReader;
  switch (type) {
    case PointField::INT8: return ByteReader::load<std::int8_t>(p, e);
    case PointField::UINT8: return ByteReader::load<std::uint8_t>(p, e);
    case PointField::INT16: return ByteReader::load<std::int16_t>(p, e);
    case PointField::UINT16: return ByteReader::load<std::uint16_t>(p, e);
    case PointField::INT32: return ByteReader::load<std::int32_t>(p, e);
    case PointField::UINT32: return ByteReader::load<std::uint32_t>(p, e);
    case PointField::FLOAT32: return ByteReader::load<float>(p, e);
    default: return ByteReader::load<double>(p, e);
  }
}

}  // namespace

PointCloud to_point_cloud(const PointCloud2& msg, const std::string& context) {
  const std::size_t n = std::size_t(msg.width) * msg.height;
  if (n > 0 && msg.point_step == 0) throw Error("PointCloud2 point_step is 0", context);
  if (msg.height > 1 && msg.row_step < std::uint64_t(msg.width) * msg.point_step)
    throw Error("PointCloud2 row_step is smaller than width * point_step", context);
  const std::uint64_t row_step = msg.height > 1 ? msg.row_step : std::uint64_t(msg.width) * msg.point_step;
  if (n > 0 && (msg.height - 1) * row_step + std::uint64_t(msg.width) * msg.point_step > msg.data.size())
    throw Error("PointCloud2 data holds " + std::to_string(msg.data.size()) + " bytes, fewer than its " +
                    std::to_string(msg.width) + " x " + std::to_string(msg.height) + " points need",
                context);
  struct Col {
    io::FieldRole role;
    std::uint32_t offset;
    std::uint8_t type;
    std::string name;
  };
  std::vector<Col> cols;
  int xyz = 0;
  std::vector<std::string_view> names;
  std::vector<bool> integer, float64;
  for (const auto& f : msg.fields) {
    const std::size_t size = datatype_size(f.datatype);
    if (size == 0) throw Error("PointCloud2 field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype), context);
    if (std::uint64_t(f.offset) + size * std::max<std::uint32_t>(f.count, 1) > msg.point_step)
      throw Error("PointCloud2 field '" + f.name + "' lies past point_step", context);
    names.push_back(f.name);
    integer.push_back(f.datatype != PointField::FLOAT32 && f.datatype != PointField::FLOAT64);
    float64.push_back(f.datatype == PointField::FLOAT64);
  }
  const std::vector<io::FieldRole> roles = io::field_roles(names, integer, float64);  // one rule set (io/point_fields.hpp)
  for (std::size_t k = 0; k < msg.fields.size(); ++k) {
    const io::FieldRole r = roles[k];
    xyz += (r == io::FieldRole::X) + (r == io::FieldRole::Y) + (r == io::FieldRole::Z);
    cols.push_back({r, msg.fields[k].offset, msg.fields[k].datatype, msg.fields[k].name});
  }
  if (xyz != 3) throw Error("PointCloud2 has no x, y and z fields", context);

  PointCloud c;
  c.stamp = to_seconds(msg.header.stamp);
  c.xyz.resize(n);
  std::vector<double> abs_time;
  std::vector<std::vector<double>*> extra_cols(cols.size(), nullptr);
  for (std::size_t k = 0; k < cols.size(); ++k) {
    switch (cols[k].role) {
      case io::FieldRole::Intensity: c.intensity.resize(n); break;
      case io::FieldRole::TimeNs: case io::FieldRole::TimeRel: c.time.resize(n); break;
      case io::FieldRole::TimeAbs: abs_time.resize(n); c.time.resize(n); break;
      case io::FieldRole::Ring: c.ring.resize(n); break;
      case io::FieldRole::Label: c.label.resize(n); break;
      case io::FieldRole::Extra: c.extras.push_back({cols[k].name, std::vector<double>(n)}); break;
      default: break;
    }
  }
  for (std::size_t k = 0, e = 0; k < cols.size(); ++k)
    if (cols[k].role == io::FieldRole::Extra) extra_cols[k] = &c.extras[e++].values;

  const io::Endian endian = msg.is_bigendian ? io::Endian::Big : io::Endian::Little;
  std::size_t i = 0;
  for (std::uint32_t row = 0; row < msg.height; ++row) {
    const char* base = msg.data.data() + row * row_step;
    for (std::uint32_t col = 0; col < msg.width; ++col, ++i) {
      const char* p = base + std::size_t(col) * msg.point_step;
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const double v = load_as_double(p + cols[k].offset, cols[k].type, endian);
        switch (cols[k].role) {
          case io::FieldRole::X: c.xyz[i].x() = v; break;
          case io::FieldRole::Y: c.xyz[i].y() = v; break;
          case io::FieldRole::Z: c.xyz[i].z() = v; break;
          case io::FieldRole::Intensity: c.intensity[i] = float(v); break;
          case io::FieldRole::TimeNs: c.time[i] = float(v * 1e-9); break;
          case io::FieldRole::TimeRel: c.time[i] = float(v); break;
          case io::FieldRole::TimeAbs: abs_time[i] = v; break;
          case io::FieldRole::Ring: c.ring[i] = std::uint16_t(std::clamp(v, 0.0, 65535.0)); break;
          case io::FieldRole::Label: c.label[i] = std::uint16_t(std::clamp(v, 0.0, 65535.0)); break;
          case io::FieldRole::Extra: (*extra_cols[k])[i] = v; break;
        }
      }
    }
  }
  // The header stamp is the reference of absolute point times; a zero stamp: the earliest point.
  if (!abs_time.empty()) io::set_absolute_times(c, abs_time, c.stamp != 0.0 ? std::optional(c.stamp) : std::nullopt);
  remove_non_finite(c);
  return c;
}

PointCloud2 to_point_cloud2(const PointCloud& cloud, const std::string& frame_id, const PointCloud2Options& opt) {
  cloud.check_consistent("PointCloud2 writer");
  PointCloud2 m;
  m.header.stamp = from_seconds(cloud.stamp);
  m.header.frame_id = frame_id;
  m.width = std::uint32_t(cloud.size());
  bool wide = false;
  for (const auto& p : cloud.xyz) wide |= p.cwiseAbs().maxCoeff() > 1e5;
  auto add = [&](const std::string& name, std::uint8_t type) {
    m.fields.push_back({name, m.point_step, type, 1});
    m.point_step += std::uint32_t(datatype_size(type));
  };
  const std::uint8_t xyz_type = wide ? PointField::FLOAT64 : PointField::FLOAT32;
  add("x", xyz_type); add("y", xyz_type); add("z", xyz_type);
  if (cloud.has_intensity()) add("intensity", PointField::FLOAT32);
  const bool ns = opt.time == TimeField::OusterNs;
  if (cloud.has_time()) add(ns ? "t" : "time", ns ? PointField::UINT32 : PointField::FLOAT32);
  if (cloud.has_ring()) add("ring", PointField::UINT16);
  if (cloud.has_label()) add("label", PointField::UINT16);
  std::vector<const ExtraField*> extras;
  for (const auto& name : opt.extras) {
    const ExtraField* e = cloud.extra(name);
    if (!e) throw Error("the cloud has no field '" + name + "' to write", "PointCloud2 writer");
    extras.push_back(e);
    add(name, PointField::FLOAT32);
  }
  // Pad to a multiple of 4 as drivers do, so viewers read aligned floats.
  m.point_step = (m.point_step + 3) / 4 * 4;
  m.row_step = m.point_step * m.width;
  m.data.assign(std::size_t(m.row_step), '\0');
  m.is_dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    char* p = m.data.data() + i * m.point_step;
    auto put = [&p](auto v) {
      std::memcpy(p, &v, sizeof v);
      p += sizeof v;
    };
    const auto& q = cloud.xyz[i];
    if (wide) { put(q.x()); put(q.y()); put(q.z()); }
    else { put(float(q.x())); put(float(q.y())); put(float(q.z())); }
    if (cloud.has_intensity()) put(cloud.intensity[i]);
    if (cloud.has_time()) {
      if (!ns) put(cloud.time[i]);
      else {
        const double t = std::llround(double(cloud.time[i]) * 1e9);
        if (!(t >= 0 && t <= double(std::numeric_limits<std::uint32_t>::max())))
          throw Error("point time " + std::to_string(cloud.time[i]) + " s does not fit a uint32 ns 't' field",
                      "PointCloud2 writer");
        put(std::uint32_t(t));
      }
    }
    if (cloud.has_ring()) put(cloud.ring[i]);
    if (cloud.has_label()) put(cloud.label[i]);
    for (const ExtraField* e : extras) put(float(e->values[i]));
  }
  return m;
}

}  // namespace sylva::ros
