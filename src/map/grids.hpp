#pragma once
// The two OpenVDB grids behind VdbMap (internal).
#include <cstdint>

#include <openvdb/openvdb.h>

#include "sylva/map/vdb_map.hpp"

namespace sylva::map {

using Index = openvdb::Index;
// Occupancy: fixed-point log-odds in int16 (D4.4 §4.2), 8^3 leaves. Registered with OpenVDB
// so that it can be written and read as "Tree_int16_5_4_3".
using OccTree = openvdb::tree::Tree4<std::int16_t, 5, 4, 3>::Type;
using OccGrid = openvdb::Grid<OccTree>;
using OccLeaf = OccTree::LeafNodeType;
using TravTree = openvdb::FloatTree;
using TravLeaf = TravTree::LeafNodeType;

struct VdbMap::Grids {
  OccGrid::Ptr occupancy;
  openvdb::FloatGrid::Ptr traversability;
};

// openvdb::initialize() and the int16 grid registration, once per process.
void init_openvdb();
// Empty grids whose index (i, j, k) is the voxel [i, i + 1) * voxel_size: centres at (i + 0.5) * size.
VdbMap::Grids make_grids(double voxel_size);

}  // namespace sylva::map
