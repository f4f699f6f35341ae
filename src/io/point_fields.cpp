#include "sylva/io/point_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sylva::io {

FieldRole field_role(std::string_view n, bool integer, bool float64, bool have_intensity) {
  if (n == "x") return FieldRole::X;
  if (n == "y") return FieldRole::Y;
  if (n == "z") return FieldRole::Z;
  if (n == "intensity" || (!have_intensity && (n == "reflectivity" || n == "signal"))) return FieldRole::Intensity;
  if (n == "t") return integer ? FieldRole::TimeNs : FieldRole::TimeRel;
  if (n == "offset_time") return FieldRole::TimeNs;
  if (n == "time" || n == "time_offset") return FieldRole::TimeRel;
  if (n == "timestamp") return float64 ? FieldRole::TimeAbs : FieldRole::TimeRel;
  if (n == "ring" || n == "line" || n == "channel") return FieldRole::Ring;
  if (n == "label") return FieldRole::Label;
  return FieldRole::Extra;
}

std::vector<FieldRole> field_roles(const std::vector<std::string_view>& names, const std::vector<bool>& integer,
                                   const std::vector<bool>& float64) {
  const bool have_intensity = std::find(names.begin(), names.end(), "intensity") != names.end();
  std::vector<FieldRole> roles;
  bool intensity = false, time = false;
  for (std::size_t k = 0; k < names.size(); ++k) {
    FieldRole r = field_role(names[k], integer[k], float64[k], have_intensity);
    const bool is_time = r == FieldRole::TimeNs || r == FieldRole::TimeRel || r == FieldRole::TimeAbs;
    if ((r == FieldRole::Intensity && intensity) || (is_time && time)) r = FieldRole::Extra;
    intensity |= r == FieldRole::Intensity, time |= is_time && r != FieldRole::Extra;
    roles.push_back(r);
  }
  return roles;
}

void set_absolute_times(PointCloud& c, const std::vector<double>& abs, std::optional<double> stamp) {
  // Livox publishes absolute nanoseconds in a float64 `timestamp`.
  const double scale = std::any_of(abs.begin(), abs.end(), [](double t) { return t > 1e12; }) ? 1e-9 : 1.0;
  double t0 = std::numeric_limits<double>::infinity();
  for (double t : abs)
    if (std::isfinite(t)) t0 = std::min(t0, t * scale);
  c.stamp = stamp ? *stamp : (std::isfinite(t0) ? t0 : 0.0);
  c.time.resize(abs.size());
  for (std::size_t i = 0; i < abs.size(); ++i) c.time[i] = float(abs[i] * scale - c.stamp);
}

}  // namespace sylva::io
