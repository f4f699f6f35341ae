// The VDB variant's cost cells (D4.4 §4): the traversability voxels projected under robot height.
#include <cmath>
#include <limits>
#include <vector>

#include "sylva/grid/grid_map.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/navigation/cost_grid.hpp"

namespace sylva::navigation {

grid::GridMap vdb_projection(const map::VdbMap& map, const Eigen::Vector2d& xy, double z_lo, double z_hi,
                             double robot_height, const PlannerConfig& c) {
  const int n = int(std::lround(c.window_m / c.resolution)) + 2;
  grid::GridMap out(c.resolution, n);
  out.move_to(xy);
  const int height = out.add_layer(layer::kVdbHeight, std::numeric_limits<float>::quiet_NaN());
  const int blocked = out.add_layer(layer::kVdbBlocked, 0.f);
  const Eigen::Vector2d lo = out.origin().cast<double>() * c.resolution, hi = lo + Eigen::Vector2d::Constant(n * c.resolution);
  const std::vector<map::OccupiedVoxel> voxels = map.occupied_voxels(
      map.key(Eigen::Vector3d(lo.x() + 1e-6, lo.y() + 1e-6, z_lo)), map.key(Eigen::Vector3d(hi.x() - 1e-6, hi.y() - 1e-6, z_hi)));
  std::vector<float>& h = out.data(height);
  std::vector<float>& b = out.data(blocked);
  // The lowest voxel of each column is its ground; above it, up to the robot height, a voxel the
  // network did not call traversable (D4.4 §4.1, p > 0.5) blocks the cell.
  for (const map::OccupiedVoxel& v : voxels) {
    const Eigen::Vector2i g = out.lattice(v.center.head<2>());
    if (!out.contains(g)) continue;
    float& e = h[out.slot(g)];
    if (!(float(v.center.z()) >= e)) e = float(v.center.z());
  }
  for (const map::OccupiedVoxel& v : voxels) {
    const Eigen::Vector2i g = out.lattice(v.center.head<2>());
    if (!out.contains(g)) continue;
    const double above = v.center.z() - h[out.slot(g)];
    const bool traversable = v.scored && v.p_traversability > c.vdb_traversable_p;
    if (!traversable && above >= c.vdb_min_height_m && above <= robot_height) b[out.slot(g)] = 1.f;
  }
  return out;
}

}  // namespace sylva::navigation
