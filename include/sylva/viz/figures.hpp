#pragma once
// The PNG figures of `sylva run`, `map` and `grid` (docs/formats.md "Figures"): a map raster
// enlarged to a readable size with a title, scale bar and colour bar or legend.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/io/image.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/viz/colormap.hpp"
#include "sylva/viz/raster.hpp"

namespace sylva::viz {

// Pixels per cell that bring the longer side to about 600 px (1..16, at most 4096 px).
int display_scale(int rows, int cols);

io::Image8 scalar_figure(const Raster& r, Colormap map, double lo, double hi, const std::string& label, const std::string& title);
// Class ids in class_colour with a legend of the classes present.
io::Image8 class_figure(const Raster& r, const std::string& title);
// A grid layer by its name (docs/formats.md "Grid outputs"): heights in cividis (m), slopes in
// magma (deg), obstacle / sky as two colours with a legend, *_class layers as classes.
io::Image8 layer_figure(const std::string& name, const Raster& r);
// The baseline elevation map next to the merged one (Overcoming Nature Fig. 8), one colour range.
io::Image8 elevation_comparison_figure(const Raster& elevation, const Raster& merged);
// The traversability raster with the estimated path (white) and the truth (red), both x, y in
// the raster's frame, and a legend.
io::Image8 trajectory_figure(const Raster& traversability, const std::vector<Eigen::Vector3d>& estimate,
                             const std::vector<Eigen::Vector3d>& truth);

// DIR/figures/{traversability,occupancy,trajectory}.png from the VDB map's occupied voxels
// (voxel_size in m) and the estimated trajectory (with the ground truth when given; no
// trajectory.png when the estimate is empty). With `known` (the map), cells the map has seen but
// holds nothing scored in are grey in the traversability figures, cells never seen black.
void write_map_figures(const std::string& dir, const std::vector<map::OccupiedVoxel>& occupied, double voxel_size,
                       const io::Trajectory& estimate, const std::optional<io::Trajectory>& truth,
                       const map::VdbMap* known = nullptr, double robot_height = 1.0);

}  // namespace sylva::viz
