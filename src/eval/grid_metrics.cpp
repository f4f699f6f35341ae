#include "sylva/eval/grid_metrics.hpp"
#include "sylva/grid/semantic_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"

namespace sylva::eval {

long Raster::index(double x, double y) const {
  const double c = std::floor((x - origin_x) / resolution), r = std::floor((y - origin_y) / resolution);
  if (!(c >= 0 && r >= 0 && c < cols && r < rows)) return -1;
  return long(r) * cols + long(c);
}

GridRecorder::GridRecorder(const Raster& raster, std::vector<std::string> layers)
    : raster_(raster), names_(std::move(layers)), observed_(raster.cells(), 0) {
  for (std::size_t i = 0; i < names_.size(); ++i) values_.emplace_back(raster.cells(), std::numeric_limits<float>::quiet_NaN());
}

void GridRecorder::record(const grid::GridMap& m) {
  std::vector<const float*> src;
  for (const auto& n : names_) src.push_back(m.data(m.layer(n)).data());
  const float* ground = m.data(m.layer(grid::layer::kGround)).data();
  for (int j = 0; j < m.size(); ++j)
    for (int i = 0; i < m.size(); ++i) {
      const Eigen::Vector2i g = m.origin() + Eigen::Vector2i(i, j);
      const std::size_t s = m.slot(g);
      if (std::isnan(ground[s])) continue;
      const Eigen::Vector2d c = m.center(g);
      const long k = raster_.index(c.x(), c.y());
      if (k < 0) continue;
      observed_[std::size_t(k)] = 1;
      for (std::size_t l = 0; l < src.size(); ++l) values_[l][std::size_t(k)] = src[l][s];
    }
}

const std::vector<float>& GridRecorder::layer(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return values_[i];
  throw Error("layer not recorded", name);
}

std::vector<std::uint8_t> footprint_mask(const Raster& r, const std::vector<Eigen::Vector3d>& poses, double length,
                                         double width) {
  std::vector<std::uint8_t> mask(r.cells(), 0);
  const double reach = 0.5 * std::hypot(length, width);
  for (const Eigen::Vector3d& p : poses) {
    const double c = std::cos(p.z()), s = std::sin(p.z());
    const int c0 = int(std::floor((p.x() - reach - r.origin_x) / r.resolution)), c1 = int(std::floor((p.x() + reach - r.origin_x) / r.resolution));
    const int r0 = int(std::floor((p.y() - reach - r.origin_y) / r.resolution)), r1 = int(std::floor((p.y() + reach - r.origin_y) / r.resolution));
    for (int row = std::max(r0, 0); row <= std::min(r1, r.rows - 1); ++row)
      for (int col = std::max(c0, 0); col <= std::min(c1, r.cols - 1); ++col) {
        const double dx = r.origin_x + (col + 0.5) * r.resolution - p.x(), dy = r.origin_y + (row + 0.5) * r.resolution - p.y();
        const double along = c * dx + s * dy, across = -s * dx + c * dy;  // base frame
        if (std::abs(along) <= 0.5 * length && std::abs(across) <= 0.5 * width) mask[std::size_t(row) * r.cols + col] = 1;
      }
  }
  return mask;
}

GridMetrics evaluate_grid(const Raster& r, const std::vector<std::uint8_t>& observed, const std::vector<float>& obstacle,
                          const std::vector<float>& slope_standard, const std::vector<float>& slope_merged,
                          const std::vector<std::uint8_t>& traversed, const std::vector<std::uint8_t>& rigid,
                          double slope_threshold_deg) {
  const std::size_t n = r.cells();
  if (observed.size() != n || obstacle.size() != n || slope_standard.size() != n || slope_merged.size() != n ||
      traversed.size() != n || rigid.size() != n)
    throw Error("grid evaluation rasters differ in size");
  const double area = r.resolution * r.resolution;
  const float thr = float(slope_threshold_deg * M_PI / 180.0);
  GridMetrics m;
  std::size_t detected = 0, intersecting = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!observed[k]) continue;
    ++m.observed_cells;
    const bool obs = obstacle[k] == 1.f;
    detected += obs;
    if (traversed[k]) {
      ++m.traversed_cells;
      intersecting += obs;
      m.steep_cells_standard += slope_standard[k] > thr;  // NaN compares false
      m.steep_cells_merged += slope_merged[k] > thr;
    }
    if (rigid[k]) {
      ++m.true_obstacle_cells;
      m.detected_true_obstacle_cells += obs;
    }
  }
  m.detected_obstacle_m2 = double(detected) * area;
  m.intersecting_obstacle_m2 = double(intersecting) * area;
  m.traversed_m2 = double(m.traversed_cells) * area;
  m.false_obstacle_percent = detected ? 100.0 * double(intersecting) / double(detected) : 0.0;
  m.obstacle_recall = m.true_obstacle_cells ? double(m.detected_true_obstacle_cells) / double(m.true_obstacle_cells) : 0.0;
  return m;
}

}  // namespace sylva::eval
