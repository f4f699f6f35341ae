#include "sylva/viz/decimate.hpp"

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::viz {

Decimation decimate(const std::vector<Eigen::Vector3d>& points, std::size_t max_points, double cell_m) {
  Decimation d;
  d.cell_m = cell_m > 0 ? cell_m : 0.1;
  if (max_points == 0 || points.size() <= max_points) {
    d.kept.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) d.kept[i] = i;
    return d;
  }
  for (int level = 1; level < 20; ++level) {
    d.cell_m *= 2;
    KeyTable seen(max_points + 1);
    d.kept.clear();
    const double inv = 1.0 / d.cell_m;
    for (std::size_t i = 0; i < points.size() && d.kept.size() <= max_points; ++i) {
      const std::int32_t next = std::int32_t(d.kept.size());
      if (seen.insert(pack_key(voxel_key(points[i], inv)), next) == next) d.kept.push_back(i);  // first point of its cell
    }
    if (d.kept.size() <= max_points) return d;
  }
  d.kept.resize(max_points);  // a degenerate spread: the first points
  return d;
}

}  // namespace sylva::viz
