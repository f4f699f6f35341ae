#include "sylva/pipeline/topdown.hpp"

#include "sylva/viz/raster.hpp"

namespace sylva::pipeline {

std::array<std::uint8_t, 3> viridis(double t) { return viz::colour(viz::Colormap::Viridis, t); }

io::Image8 traversability_image(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size, double robot_height,
                                const map::VdbMap* known, int max_pixels) {
  viz::Raster r = viz::traversability_raster(occupied, voxel_size, max_pixels, robot_height);
  if (known) viz::mark_known_cells(r, *known);
  return viz::render_scalar(r, viz::Colormap::Viridis, 0.0, 1.0, {0, 0, 0}, viz::Rgb{110, 110, 110});
}

}  // namespace sylva::pipeline
