#pragma once
// What a point-cloud reader returns: the points and the facts its header states.
#include <string>
#include <utility>
#include <vector>

#include "sylva/core/point_cloud.hpp"

namespace sylva::io {

struct CloudFile {
  PointCloud cloud;
  std::string format;  // e.g. "PLY binary_little_endian", "LAS 1.2 point format 1"
  // Header facts in file order, for `sylva info` (version, scale, offset, units...).
  std::vector<std::pair<std::string, std::string>> header;
};

// Writers store xyz as float32 unless a coordinate exceeds 1e5 m (georeferenced
// data), where float32 would lose the millimetres (its step at 1e6 m is 6 cm).
inline bool needs_double_xyz(const PointCloud& cloud) {
  for (const auto& p : cloud.xyz)
    if (p.allFinite() && p.cwiseAbs().maxCoeff() > 1e5) return true;
  return false;
}

}  // namespace sylva::io
