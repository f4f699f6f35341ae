#include "sylva/navigation/cost_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/grid/grid_map.hpp"
#include "sylva/grid/semantic_grid.hpp"

namespace sylva::navigation {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Each cost cell takes the highest known value of the grid cells whose centres fall into it
// (an obstacle anywhere in the cell counts), NaN where none is known.
std::vector<float> resample_max(const grid::GridMap& map, const std::string& layer, const CostGrid& g) {
  std::vector<float> out(std::size_t(g.n) * std::size_t(g.n), kNaN);
  const std::vector<float>& data = map.data(map.layer(layer));
  const int sub = std::max(1, int(std::lround(g.resolution / map.resolution())));
  const double step = g.resolution / sub;
  for (int j = 0; j < g.n; ++j)
    for (int i = 0; i < g.n; ++i) {
      float best = kNaN;
      for (int b = 0; b < sub; ++b)
        for (int a = 0; a < sub; ++a) {
          const Eigen::Vector2d p = g.origin + Eigen::Vector2d((i * sub + a + 0.5) * step, (j * sub + b + 0.5) * step);
          const Eigen::Vector2i l = map.lattice(p);
          if (!map.contains(l)) continue;
          const float v = data[map.slot(l)];
          if (!std::isnan(v) && (std::isnan(best) || v > best)) best = v;
        }
      out[std::size_t(j) * g.n + i] = best;
    }
  return out;
}

}  // namespace

const char* to_string(MapVariant m) {
  switch (m) {
    case MapVariant::Merged: return "merged";
    case MapVariant::Elevation: return "elevation";
    case MapVariant::Vdb: return "vdb";
  }
  return "?";
}

MapVariant parse_map_variant(const std::string& name) {
  if (name == "merged") return MapVariant::Merged;
  if (name == "elevation") return MapVariant::Elevation;
  if (name == "vdb") return MapVariant::Vdb;
  throw Error("--map must be merged, elevation or vdb", name);
}

CostGrid CostGrid::centred(const Eigen::Vector2d& xy, double resolution, double side) {
  CostGrid g;
  g.resolution = resolution;
  g.n = std::max(3, int(std::lround(side / resolution)));
  // Snapped to the resolution's lattice so that consecutive windows share cell boundaries.
  const Eigen::Vector2d lo = xy - Eigen::Vector2d::Constant(0.5 * g.n * resolution);
  g.origin = (lo / resolution).array().floor().matrix() * resolution;
  g.cell.assign(std::size_t(g.n) * g.n, Cell::Unknown);
  return g;
}

Eigen::Vector2i CostGrid::index(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d f = (xy - origin) / resolution;
  return {int(std::floor(f.x())), int(std::floor(f.y()))};
}

void classify_heights(CostGrid& g, const std::vector<float>& h, const std::vector<float>& slope,
                      const std::vector<std::uint8_t>& blocked, const PlannerConfig& c) {
  const float max_slope = float(c.max_slope_deg * M_PI / 180.0);
  for (int j = 0; j < g.n; ++j)
    for (int i = 0; i < g.n; ++i) {
      const std::size_t s = std::size_t(j) * g.n + i;
      if (!blocked.empty() && blocked[s]) {
        g.cell[s] = Cell::Lethal;
        continue;
      }
      if (std::isnan(h[s])) continue;  // unknown
      bool lethal = !slope.empty() && !std::isnan(slope[s]) && slope[s] > max_slope;
      for (int dj = -1; dj <= 1 && !lethal; ++dj)
        for (int di = -1; di <= 1 && !lethal; ++di) {
          if (!g.inside(i + di, j + dj)) continue;
          const float o = h[std::size_t(j + dj) * g.n + (i + di)];
          lethal = !std::isnan(o) && std::abs(o - h[s]) > float(c.max_step_m);
        }
      g.cell[s] = lethal ? Cell::Lethal : Cell::Free;
    }
}

CostGrid cost_from_grid(const grid::GridMap& map, MapVariant variant, const Eigen::Vector2d& xy, const PlannerConfig& c) {
  CostGrid g = CostGrid::centred(xy, c.resolution, c.window_m);
  if (variant == MapVariant::Vdb) {
    const std::vector<float> h = resample_max(map, layer::kVdbHeight, g);
    const std::vector<float> b = resample_max(map, layer::kVdbBlocked, g);
    std::vector<std::uint8_t> blocked(b.size());
    for (std::size_t s = 0; s < b.size(); ++s) blocked[s] = b[s] == 1.f;
    classify_heights(g, h, {}, blocked, c);
    return g;
  }
  const bool merged = variant == MapVariant::Merged;
  const std::vector<float> h = resample_max(map, merged ? grid::layer::kMerged : grid::layer::kElevation, g);
  const std::vector<float> slope =
      resample_max(map, merged ? grid::layer::kSlopeMerged : grid::layer::kSlopeElevation, g);
  std::vector<std::uint8_t> blocked;
  if (merged) {  // ON §IV-E binary obstacle layer: rigid and soft obstacles within robot height
    const std::vector<float> obstacle = resample_max(map, grid::layer::kObstacle, g);
    blocked.resize(obstacle.size());
    for (std::size_t s = 0; s < obstacle.size(); ++s) blocked[s] = obstacle[s] == 1.f;
  }
  classify_heights(g, h, slope, blocked, c);
  return g;
}

}  // namespace sylva::navigation

namespace sylva::navigation {

void inflate(CostGrid& g, const PlannerConfig& c) {
  const std::size_t N = std::size_t(g.n) * g.n;
  std::vector<float> d(N, std::numeric_limits<float>::infinity());  // metres to the nearest lethal cell
  const int R = int(std::ceil((c.inflation_m + c.soft_m) / g.resolution));
  struct Offset {
    int di, dj;
    float d;
  };
  std::vector<Offset> disc;
  for (int dj = -R; dj <= R; ++dj)
    for (int di = -R; di <= R; ++di)
      if (std::hypot(di, dj) <= R) disc.push_back({di, dj, float(g.resolution * std::hypot(di, dj))});
  for (int j = 0; j < g.n; ++j)
    for (int i = 0; i < g.n; ++i) {
      if (g.at(i, j) != Cell::Lethal) continue;
      d[std::size_t(j) * g.n + i] = 0.f;
      // Only a lethal cell with a non-lethal 4-neighbour can be the nearest one to a free cell.
      bool border = false;
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}})
        border = border || (g.inside(i + di, j + dj) && g.at(i + di, j + dj) != Cell::Lethal);
      if (!border) continue;
      for (const Offset& o : disc) {
        if (!g.inside(i + o.di, j + o.dj)) continue;
        float& e = d[std::size_t(j + o.dj) * g.n + (i + o.di)];
        e = std::min(e, o.d);
      }
    }
  g.cost.assign(N, std::numeric_limits<float>::infinity());
  for (std::size_t s = 0; s < N; ++s) {
    if (d[s] <= c.inflation_m) continue;  // the footprint would touch the lethal cell
    const double soft = d[s] < c.inflation_m + c.soft_m ? c.soft_cost * (1.0 - (d[s] - c.inflation_m) / c.soft_m) : 0.0;
    g.cost[s] = float(1.0 + soft + (g.cell[s] == Cell::Unknown ? c.unknown_cost : 0.0));
  }
}

}  // namespace sylva::navigation
