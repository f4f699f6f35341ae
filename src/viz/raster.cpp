#include "sylva/viz/raster.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>

namespace sylva::viz {

namespace {

template <class Colour>
io::Image8 render(const Raster& r, Colour colour_of) {
  io::Image8 im{r.cols, r.rows, 3, std::vector<std::uint8_t>(std::size_t(r.rows) * r.cols * 3)};
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const Rgb c = colour_of(r.values[std::size_t(row) * r.cols + col]);
      std::memcpy(&im.data[(std::size_t(r.rows - 1 - row) * r.cols + col) * 3], c.data(), 3);  // +y up
    }
  return im;
}

// Columns of the occupied voxels; `better(v, k)` says whether voxel v replaces the column's
// current pick (k: its key z, INT_MIN / INT_MAX when none), `value(v)` what the cell stores.
template <class Better, class Value>
Raster column_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells, Better better,
                     Value value) {
  int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;
  for (const auto& v : occupied) {
    x0 = std::min(x0, v.key.x()), x1 = std::max(x1, v.key.x());
    y0 = std::min(y0, v.key.y()), y1 = std::max(y1, v.key.y());
  }
  if (occupied.empty()) x0 = y0 = x1 = y1 = 0;
  max_cells = std::max(max_cells, 1);
  auto crop = [&](int& lo, int& hi) {
    if (hi - lo + 1 <= max_cells) return;
    lo = lo + (hi - lo) / 2 - max_cells / 2, hi = lo + max_cells - 1;
  };
  crop(x0, x1), crop(y0, y1);
  Raster r;
  r.cols = x1 - x0 + 1, r.rows = y1 - y0 + 1;
  r.origin_x = x0 * voxel_size, r.origin_y = y0 * voxel_size, r.resolution = voxel_size;
  r.values.assign(std::size_t(r.rows) * r.cols, std::numeric_limits<float>::quiet_NaN());
  std::vector<int> pick(r.values.size(), 0);
  std::vector<bool> has(r.values.size(), false);
  for (const auto& v : occupied) {
    const int x = v.key.x() - x0, y = v.key.y() - y0;
    if (x < 0 || y < 0 || x >= r.cols || y >= r.rows) continue;
    const std::size_t k = std::size_t(y) * r.cols + x;
    if (!better(v, has[k], pick[k])) continue;
    has[k] = true, pick[k] = v.key.z(), r.values[k] = value(v);
  }
  return r;
}

}  // namespace

io::Image8 render_scalar(const Raster& r, Colormap map, double lo, double hi, Rgb unknown, std::optional<Rgb> seen_free) {
  return render(r, [&](float v) {
    if (std::isnan(v)) return unknown;
    if (seen_free && v == kSeenFree) return *seen_free;
    return colour(map, hi > lo ? (v - lo) / (hi - lo) : 0.0);
  });
}

io::Image8 render_classes(const Raster& r, Rgb unknown) {
  return render(r, [&](float v) { return std::isnan(v) || v < 0 ? unknown : class_colour(int(v)); });
}

std::pair<double, double> value_range(const Raster& r) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float v : r.values)
    if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  if (!(hi > lo)) return {std::isfinite(lo) ? lo : 0.0, std::isfinite(lo) ? lo + 1.0 : 1.0};
  return {lo, hi};
}

Raster traversability_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells,
                             double robot_height) {
  // The ground of each column first: its lowest scored voxel.
  Raster ground = column_raster(
      occupied, voxel_size, max_cells, [](const map::OccupiedVoxel& v, bool has, int z) { return v.scored && (!has || v.key.z() < z); },
      [](const map::OccupiedVoxel& v) { return float(v.key.z()); });
  const int band = int(std::lround(robot_height / voxel_size));
  Raster r = ground;
  std::fill(r.values.begin(), r.values.end(), std::numeric_limits<float>::quiet_NaN());
  const int x0 = int(std::lround(r.origin_x / voxel_size)), y0 = int(std::lround(r.origin_y / voxel_size));
  for (const auto& v : occupied) {
    const int x = v.key.x() - x0, y = v.key.y() - y0;
    if (!v.scored || x < 0 || y < 0 || x >= r.cols || y >= r.rows) continue;
    const std::size_t k = std::size_t(y) * r.cols + x;
    if (v.key.z() - int(ground.values[k]) > band) continue;  // above the robot: not in its way
    if (std::isnan(r.values[k]) || v.p_traversability < r.values[k]) r.values[k] = v.p_traversability;
  }
  return r;
}

void mark_known_cells(Raster& r, const map::VdbMap& vdb) {
  const double inv = 1.0 / r.resolution;
  const int x0 = int(std::lround(r.origin_x * inv)), y0 = int(std::lround(r.origin_y * inv));
  vdb.for_each_known([&](const Eigen::Vector3i& key, std::int16_t) {
    const int x = key.x() - x0, y = key.y() - y0;
    if (x < 0 || y < 0 || x >= r.cols || y >= r.rows) return;
    float& v = r.values[std::size_t(y) * r.cols + x];
    if (std::isnan(v)) v = kSeenFree;
  });
}

Raster occupancy_height_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells) {
  return column_raster(
      occupied, voxel_size, max_cells, [](const map::OccupiedVoxel& v, bool has, int z) { return !has || v.key.z() > z; },
      [](const map::OccupiedVoxel& v) { return float(v.center.z()); });
}

}  // namespace sylva::viz
