#pragma once
// The top-down traversability image of `sylva run` (traversability.png), coloured like D4.4 Fig. 1:
// viridis from dark blue (p_traversability 0, not traversable) to yellow (1, traversable).
#include <array>
#include <cstdint>
#include <vector>

#include "sylva/io/image.hpp"
#include "sylva/map/vdb_map.hpp"

namespace sylva::pipeline {

// Viridis colour of t in [0, 1] (clamped).
std::array<std::uint8_t, 3> viridis(double t);

// One pixel per voxel column (x right, y up), from the lowest occupied voxel of the column that has
// a fused traversability score; columns without one are black. An image of at least 1x1 pixel;
// at most max_pixels along a side (larger maps are cropped around their centre).
io::Image8 traversability_image(const std::vector<map::OccupiedVoxel>& occupied, int max_pixels = 4096);

}  // namespace sylva::pipeline
