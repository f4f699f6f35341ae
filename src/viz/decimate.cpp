#include "sylva/viz/decimate.hpp"

#include <cmath>
#include <unordered_set>

namespace sylva::viz {

namespace {

std::uint64_t cell_key(const Eigen::Vector3d& p, double cell) {
  const auto k = [&](double v) { return std::uint64_t(std::int64_t(std::floor(v / cell)) & 0x1FFFFF); };  // 21 bits each
  return k(p.x()) << 42 | k(p.y()) << 21 | k(p.z());
}

}  // namespace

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
    std::unordered_set<std::uint64_t> seen;
    seen.reserve(points.size());
    d.kept.clear();
    for (std::size_t i = 0; i < points.size() && d.kept.size() <= max_points; ++i)
      if (seen.insert(cell_key(points[i], d.cell_m)).second) d.kept.push_back(i);
    if (d.kept.size() <= max_points) return d;
  }
  d.kept.resize(max_points);  // a degenerate spread: the first points
  return d;
}

}  // namespace sylva::viz
