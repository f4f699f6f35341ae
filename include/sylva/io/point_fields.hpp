#pragma once
// The standard fields of a PointCloud from a file's or a message's named per-point fields: one rule
// set for PLY, PCD and PointCloud2 (docs/DECISIONS.md "Field mapping from files"). Every field no
// rule claims is an extra of the same name.
#include <optional>
#include <string_view>
#include <vector>

#include "sylva/core/point_cloud.hpp"

namespace sylva::io {

enum class FieldRole { X, Y, Z, Intensity, TimeNs, TimeRel, TimeAbs, Ring, Label, Extra };

// x y z; intensity (reflectivity or signal when there is no intensity: Ouster); t (integer: ns since
// the scan start, Ouster; float: seconds) and offset_time (ns, Livox); time and time_offset
// (seconds since the scan start); timestamp (float64: absolute seconds, or ns when > 1e12; else
// relative seconds); ring, line, channel; label.
FieldRole field_role(std::string_view name, bool integer, bool float64, bool have_intensity);

// The roles of a record's fields in order: the first intensity and the first time field win, later
// ones are extras.
std::vector<FieldRole> field_roles(const std::vector<std::string_view>& names, const std::vector<bool>& integer,
                                   const std::vector<bool>& float64);

// Absolute per-point times (seconds, or ns when any exceeds 1e12) into `time` relative to the
// cloud's stamp: `stamp` when given, else the earliest time.
void set_absolute_times(PointCloud& cloud, const std::vector<double>& absolute, std::optional<double> stamp);

}  // namespace sylva::io
