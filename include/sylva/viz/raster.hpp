#pragma once
// Top-down rasters and their colouring. A Raster follows the grid convention of docs/formats.md:
// row-major, row 0 at the lowest y, NaN = unknown; images are drawn north up (+y at the top).
#include <optional>
#include <vector>

#include "sylva/io/image.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/viz/colormap.hpp"

namespace sylva::viz {

struct Raster {
  std::vector<float> values;
  int rows = 0, cols = 0;
  double origin_x = 0, origin_y = 0, resolution = 1;  // world x, y of cell (0, 0)'s corner; m per cell
};

// One pixel per cell: t = (v - lo) / (hi - lo) in the colour map; unknown cells in `unknown`.
// Cells of value kSeenFree (mark_known_cells) get seen_free when given.
constexpr float kSeenFree = -1.0f;
io::Image8 render_scalar(const Raster& r, Colormap map, double lo, double hi, Rgb unknown,
                         std::optional<Rgb> seen_free = std::nullopt);
// One pixel per cell in class_colour (values are class ids); unknown or negative cells in `unknown`.
io::Image8 render_classes(const Raster& r, Rgb unknown);
// Finite min and max of the values ({0, 1} when none or all equal).
std::pair<double, double> value_range(const Raster& r);

// Top-down rasters of the VDB map, one cell per voxel column, at most max_cells a side (cropped
// around the centre); a 1 x 1 NaN raster without voxels.
// Traversability (D4.4 Fig. 1) as a planner sees it: the least traversable scored voxel of the column
// within robot_height above its lowest scored voxel (the ground), so that trunks, rocks and logs stand
// out on traversable ground and canopy overhead does not hide it; NaN where no voxel has a score.
Raster traversability_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells = 4096,
                             double robot_height = 1.0);
// Marks the NaN cells of a traversability raster the map knows (observed free) with -1, so that a
// figure tells seen-and-free from never seen.
void mark_known_cells(Raster& r, const map::VdbMap& vdb);
// Occupancy: the height (m, voxel centre z) of the column's highest occupied voxel.
Raster occupancy_height_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells = 4096);

}  // namespace sylva::viz
