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

}  // namespace sylva::io
