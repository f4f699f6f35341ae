#pragma once
// Per-cell rules of the semantic grid as free functions (grid_map style filters over layers).
#include <cstdint>

#include "sylva/grid/config.hpp"
#include "sylva/grid/grid_map.hpp"

namespace sylva::grid {

// ON §IV-C: where a point lies relative to the smoothed ground.
enum class Sector : std::uint8_t { Ground, Obstacle, Sky, Above };
inline Sector sector_of(double height_above_ground, double obstacle_threshold, double robot_height, double max_height) {
  if (height_above_ground < obstacle_threshold) return Sector::Ground;
  if (height_above_ground < robot_height) return Sector::Obstacle;
  if (height_above_ground < max_height) return Sector::Sky;
  return Sector::Above;
}

// ON §IV-B: circular mean filter of radius `radius` (m) from layer `src` into `dst`, ignoring
// NaN cells. A cell NaN in `src` takes the mean of its neighbours if `fallback` (a layer index,
// or -1) holds a value there (the neighbours' mean, or the fallback value without neighbours);
// otherwise it stays NaN (never observed).
void circular_mean_filter(GridMap& map, int src, int dst, double radius, int fallback = -1);

// Circular minimum filter (erosion) of radius `radius` (m), NaN cells ignored; a cell with no
// valid neighbour (itself included) is NaN.
void circular_min_filter(GridMap& map, int src, int dst, double radius);
// dst = src where src <= floor + max_step, else NaN (outlier cells above the local minimum).
void reject_above(GridMap& map, int src, int floor, int dst, double max_step);

// ON §IV-D: one semantic observation of a cell: n[c] hits per class (weights), k classes.
// L[c] += log(p / (1 - p)) with p = n[c] / N clamped to [eps, 1 - eps]; |L| <= limit.
// Returns the argmax class; L is k separate layers at the same slot.
void accumulate_class_log_odds(float* const* L, std::size_t slot, const float* n, int k, double eps, double limit);
int argmax_class(const float* const* L, std::size_t slot, int k);

// ON §IV-E: L_t = L_{t-1} + L(p_hit) [if hit] + L(p_miss), clamped.
inline float occupancy_update(float L, bool hit, float l_hit, float l_miss, float lo, float hi) {
  const float v = L + (hit ? l_hit : 0.f) + l_miss;
  return v < lo ? lo : (v > hi ? hi : v);
}

// Baseline elevation map, one height measurement z with variance var_z in scan `scan` (elevation_mapping's
// fusion: Kalman update; a measurement beyond the Mahalanobis threshold is a second height in the
// cell: within one scan the higher wins, across scans the cell's variance grows).
void fuse_height(float& h, float& var, float& scan_of_h, float z, float var_z, float scan, const ElevationMapConfig& c);

// Slope (rad) of the least-squares plane through the valid cells of the 3x3 neighbourhood
// (surface normal angle to z); NaN with fewer than 5 valid cells or the centre unknown.
void slope_filter(GridMap& map, int src, int dst);

}  // namespace sylva::grid
