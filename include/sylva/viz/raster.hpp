#pragma once
// Top-down rasters and their colouring. A Raster follows the grid convention of docs/formats.md:
// row-major, row 0 at the lowest y, NaN = unknown; images are drawn north up (+y at the top).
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
io::Image8 render_scalar(const Raster& r, Colormap map, double lo, double hi, Rgb unknown);
// One pixel per cell in class_colour (values are class ids); unknown or negative cells in `unknown`.
io::Image8 render_classes(const Raster& r, Rgb unknown);
// Finite min and max of the values ({0, 1} when none or all equal).
std::pair<double, double> value_range(const Raster& r);

// Top-down rasters of the VDB map, one cell per voxel column, at most max_cells a side (cropped
// around the centre); a 1 x 1 NaN raster without voxels.
// Traversability: p_traversability of the column's lowest voxel with a fused score (D4.4 Fig. 1).
Raster traversability_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells = 4096);
// Occupancy: the height (m, voxel centre z) of the column's highest occupied voxel.
Raster occupancy_height_raster(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, int max_cells = 4096);

}  // namespace sylva::viz
