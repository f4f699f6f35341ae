#pragma once
// The top-down traversability image of `sylva run` and `sylva map` (traversability.png), coloured
// like D4.4 Fig. 1: viridis from dark blue (p_traversability 0, not traversable) to yellow (1).
// Per voxel column the least traversable scored voxel within robot height above the ground
// (viz::traversability_raster): trunks, rocks and logs stand out on traversable ground. Never seen:
// black; seen (known to the map) but nothing scored there: grey.
#include <array>
#include <cstdint>
#include <vector>

#include "sylva/io/image.hpp"
#include "sylva/map/vdb_map.hpp"

namespace sylva::pipeline {

// Viridis colour of t in [0, 1] (clamped).
std::array<std::uint8_t, 3> viridis(double t);

// One pixel per voxel column (x right, y up); at least 1x1 pixel, at most max_pixels along a side
// (larger maps are cropped around their centre). `known`: the map, to tell seen cells from unseen.
io::Image8 traversability_image(const std::vector<map::OccupiedVoxel>& occupied, double voxel_size = 1.0,
                                double robot_height = 1.0, const map::VdbMap* known = nullptr, int max_pixels = 4096);

}  // namespace sylva::pipeline
