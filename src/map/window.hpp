#pragma once
// The state of the map's rolling window (internal; src/map/window.cpp).
#include "sylva/map/vdb_map.hpp"
#include "tile_store.hpp"

namespace sylva::map {

struct VdbMap::Window {
  TileStore store;
  WindowStats stats;
};

}  // namespace sylva::map
