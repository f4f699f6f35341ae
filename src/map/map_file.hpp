#pragma once
// Reading and writing the grids of a sylva map file (internal): map.vdb and the window's tiles
// are the same format (docs/formats.md), so VdbMap::load opens either.
#include <string>

#include "grids.hpp"

namespace sylva::map {

struct MapFile {
  MapConfig config;  // the map's parameters (window: default, it is not stored)
  VdbMap::Grids grids;
};

// OpenVDB .vdb with the grids "occupancy" and "traversability" and the config as metadata,
// written atomically.
void write_map_file(const std::string& path, const VdbMap::Grids& grids, const MapConfig& config);
// Throws sylva::Error when the file is not a sylva map.
MapFile read_map_file(const std::string& path);
// Moves every leaf of `from` into `to` (a leaf already in `to` at the same place is replaced).
void move_leaves(VdbMap::Grids& from, VdbMap::Grids& to);

}  // namespace sylva::map
