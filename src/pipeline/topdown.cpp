#include "sylva/pipeline/topdown.hpp"

#include "sylva/viz/raster.hpp"

namespace sylva::pipeline {

std::array<std::uint8_t, 3> viridis(double t) { return viz::colour(viz::Colormap::Viridis, t); }

io::Image8 traversability_image(const std::vector<map::OccupiedVoxel>& occupied, int max_pixels) {
  // One cell per voxel column (voxel size 1: only the pixel grid matters here); no score: black.
  return viz::render_scalar(viz::traversability_raster(occupied, 1.0, max_pixels), viz::Colormap::Viridis, 0.0, 1.0, {0, 0, 0});
}

}  // namespace sylva::pipeline
