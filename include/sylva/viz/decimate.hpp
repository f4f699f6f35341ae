#pragma once
// Level of detail for the 3D viewer: a large map is sent as at most N points, one per cell of a
// grid whose cell doubles from the map's voxel size until N cells hold all points.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace sylva::viz {

struct Decimation {
  std::vector<std::size_t> kept;  // indices into the input, in input order
  double cell_m = 0;              // the cell used (the input cell when nothing was dropped)
};

// One point (the first) per occupied cell of size cell_m * 2^k, the smallest k with at most
// max_points cells; max_points 0 keeps everything.
Decimation decimate(const std::vector<Eigen::Vector3d>& points, std::size_t max_points, double cell_m);

}  // namespace sylva::viz
