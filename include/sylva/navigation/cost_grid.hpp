#pragma once
// The local planner's cost grid (issue 23): a robot-centred square of cells, each unknown, free or
// lethal, from one of sylva's maps, then inflated by the footprint. Built from
//   the merged semantic grid (Overcoming Nature §IV-F): the obstacle layer, steps and slope of the
//     merged elevation (grass flattened to the ground);
//   the elevation map alone (the baseline, geometry only): steps and slope of the elevation layer;
//   the VDB map (D4.4 §4): occupied voxels below robot height that are not traversable, and the
//     steps of the columns' lowest voxels.
// The same PlannerConfig applies to all three.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/navigation/config.hpp"

namespace sylva::grid {
class GridMap;
}
namespace sylva::map {
class VdbMap;
}

namespace sylva::navigation {

enum class MapVariant { Merged, Elevation, Vdb };
const char* to_string(MapVariant m);
MapVariant parse_map_variant(const std::string& name);  // throws sylva::Error

enum class Cell : std::uint8_t { Unknown, Free, Lethal };

struct CostGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world x, y of cell (0, 0)'s lower corner
  double resolution = 0.2;
  int n = 0;
  std::vector<Cell> cell;    // n * n, row-major (j * n + i), i along x
  std::vector<float> cost;   // after inflate(): traversal cost per cell (infinity: lethal)

  static CostGrid centred(const Eigen::Vector2d& xy, double resolution, double side);
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < n && j < n; }
  Eigen::Vector2i index(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d center(int i, int j) const { return origin + resolution * Eigen::Vector2d(i + 0.5, j + 0.5); }
  Cell& at(int i, int j) { return cell[std::size_t(j) * std::size_t(n) + std::size_t(i)]; }
  Cell at(int i, int j) const { return cell[std::size_t(j) * std::size_t(n) + std::size_t(i)]; }
  float cost_at(int i, int j) const { return cost[std::size_t(j) * std::size_t(n) + std::size_t(i)]; }
};

// Lethal where a cell's height differs from a neighbour's by more than max_step or the slope is
// steeper; free where the height is known; heights NaN: unknown. Also lethal where `blocked` is.
void classify_heights(CostGrid& g, const std::vector<float>& height, const std::vector<float>& slope,
                      const std::vector<std::uint8_t>& blocked, const PlannerConfig& c);

// Layers of the VDB projection (vdb_projection below).
namespace layer {
inline constexpr const char* kVdbHeight = "vdb_height";    // lowest occupied voxel of the column (NaN: none)
inline constexpr const char* kVdbBlocked = "vdb_blocked";  // 1: a non-traversable voxel below robot height
}  // namespace layer

// The cell classes from the grid layers of the variant, window around xy: merged / elevation from
// the semantic grid's layers, vdb from vdb_projection's.
CostGrid cost_from_grid(const grid::GridMap& map, MapVariant variant, const Eigen::Vector2d& xy, const PlannerConfig& c);
// The VDB map's voxels between z_lo and z_hi projected onto a window of planner cells around xy:
// each column's lowest occupied voxel, and whether a voxel that is not traversable lies from
// vdb_min_height_m above it up to robot_height.
grid::GridMap vdb_projection(const map::VdbMap& map, const Eigen::Vector2d& xy, double z_lo, double z_hi,
                             double robot_height, const PlannerConfig& c);

// Costs from the classes: lethal cells grown by inflation_m (exact distance), a soft band around
// them, unknown cells dearer.
void inflate(CostGrid& g, const PlannerConfig& c);

}  // namespace sylva::navigation
