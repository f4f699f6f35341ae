// The map's rolling window (issue 22, MapConfig::window): whole tiles (level-1 internal nodes of
// the VDB trees, 128^3 voxels) move between memory and tile files. OpenVDB moves a node by its
// pointer (stealNode / addLeaf), so a tile costs its file's write or read, not a copy. Exact by
// construction: integrate() reads back every tile on disk that its rays touch before it updates
// anything (read_tiles), so each voxel's update sequence is the unbounded map's (D4.4 §4.2
// updates are not additive once clamped: a voxel must never be updated in two places).
#include <algorithm>
#include <cmath>

#include "map_file.hpp"
#include "sylva/core/allocator.hpp"
#include "sylva/core/error.hpp"
#include "window.hpp"

namespace sylva::map {

namespace {

using OccNode1 = OccTree::RootNodeType::ChildNodeType::ChildNodeType;
using TravNode1 = TravTree::RootNodeType::ChildNodeType::ChildNodeType;
static_assert(OccNode1::DIM == kTileVoxels && TravNode1::DIM == kTileVoxels, "a tile is one level-1 node");

openvdb::Coord tile_origin(const VoxelKey& t) {
  return {t.x() * kTileVoxels, t.y() * kTileVoxels, t.z() * kTileVoxels};
}

// Tiles in memory: the level-1 nodes of both trees, sorted.
template <class Tree>
void add_resident(const Tree& tree, std::vector<VoxelKey>& out) {
  for (auto n2 = tree.root().cbeginChildOn(); n2; ++n2)
    for (auto n1 = n2->cbeginChildOn(); n1; ++n1) {
      const openvdb::Coord& o = n1->origin();
      out.push_back(tile_of(VoxelKey(o.x(), o.y(), o.z())));
    }
}

std::vector<VoxelKey> resident_tiles(const VdbMap::Grids& g) {
  std::vector<VoxelKey> t;
  add_resident(g.occupancy->tree(), t);
  add_resident(g.traversability->tree(), t);
  const auto less = [](const VoxelKey& a, const VoxelKey& b) { return pack_key(a) < pack_key(b); };
  std::sort(t.begin(), t.end(), less);
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// Distance from p (metres) to the tile's box.
double distance_to_tile(const Eigen::Vector3d& p, const VoxelKey& t, double voxel) {
  const Eigen::Vector3d lo = voxel_corner(t * kTileVoxels, voxel), hi = lo + Eigen::Vector3d::Constant(kTileVoxels * voxel);
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

// The tile's leaves moved out of `tree` into `to`; the emptied level-1 node deleted.
template <class Node1, class Tree>
void take_tile(Tree& tree, const openvdb::Coord& origin, Tree& to) {
  Node1* node = tree.root().template stealNode<Node1>(origin, tree.background(), false);
  if (!node) return;
  std::vector<typename Tree::LeafNodeType*> leaves;
  node->stealNodes(leaves, tree.background(), false);
  for (auto* leaf : leaves) to.addLeaf(leaf);
  delete node;
}

// Copies of the tile's leaves into `to` (the tile stays).
template <class Node1, class Tree>
void copy_tile(const Tree& tree, const openvdb::Coord& origin, Tree& to) {
  const Node1* node = tree.root().template probeConstNode<Node1>(origin);
  if (!node) return;
  for (auto leaf = node->cbeginChildOn(); leaf; ++leaf) to.addLeaf(new typename Tree::LeafNodeType(*leaf));
}

// Level-2 nodes left without children (256 KB each in the int16 tree) go too.
template <class Tree>
void drop_empty_branches(Tree& tree) {
  using Node2 = typename Tree::RootNodeType::ChildNodeType;
  std::vector<openvdb::Coord> empty;
  for (auto n2 = tree.root().cbeginChildOn(); n2; ++n2)
    if (n2->getChildMask().isOff() && n2->getValueMask().isOff()) empty.push_back(n2->origin());
  for (const openvdb::Coord& c : empty) delete tree.root().template stealNode<Node2>(c, tree.background(), false);
  tree.root().eraseBackgroundTiles();
  tree.clearAllAccessors();
}

}  // namespace

void VdbMap::write_tiles_out(const std::vector<VoxelKey>& tiles, bool keep) {
  for (const VoxelKey& t : tiles) {
    Grids tile = make_grids(config_.voxel_size);
    if (keep) {
      copy_tile<OccNode1>(grids_->occupancy->tree(), tile_origin(t), tile.occupancy->tree());
      copy_tile<TravNode1>(grids_->traversability->tree(), tile_origin(t), tile.traversability->tree());
    } else {
      take_tile<OccNode1>(grids_->occupancy->tree(), tile_origin(t), tile.occupancy->tree());
      take_tile<TravNode1>(grids_->traversability->tree(), tile_origin(t), tile.traversability->tree());
    }
    write_map_file(window_->store.path(t), tile, config_);  // replaces an older version of the tile
    window_->store.wrote(t);
    ++window_->stats.tiles_written;
  }
  if (tiles.empty() || keep) return;
  drop_empty_branches(grids_->occupancy->tree());
  drop_empty_branches(grids_->traversability->tree());
  return_freed_memory();  // the tiles' leaves: else RSS keeps the window's peak (the heap keeps freed memory)
}

void VdbMap::read_tiles(const std::vector<VoxelKey>& tiles) {
  if (!window_ || window_->store.size() == 0) return;
  for (const VoxelKey& t : tiles) {
    if (!window_->store.on_disk(t)) continue;
    const openvdb::Coord o = tile_origin(t);
    if (grids_->occupancy->tree().root().probeConstNode<OccNode1>(o) ||
        grids_->traversability->tree().root().probeConstNode<TravNode1>(o))
      continue;  // in memory already (read back earlier, not evicted since)
    MapFile f = read_map_file(window_->store.path(t));
    move_leaves(f.grids, *grids_);
    ++window_->stats.tiles_read;
  }
}

void VdbMap::move_window(const Eigen::Vector3d& sensor) {
  if (!window_) return;
  std::vector<VoxelKey> far;
  for (const VoxelKey& t : resident_tiles(*grids_))
    if (distance_to_tile(sensor, t, config_.voxel_size) > config_.window.radius) far.push_back(t);
  write_tiles_out(far, false);
}

std::size_t VdbMap::write_tiles(const std::string& dir) {
  if (!window_) throw Error("write_tiles needs the map's window (map.window.radius > 0)", dir);
  write_tiles_out(resident_tiles(*grids_), true);
  window_->store.move_to(dir);
  return window_->store.size();
}

VdbMap::WindowStats VdbMap::window_stats() const {
  if (!window_) return {};
  WindowStats s = window_->stats;
  s.tiles_on_disk = window_->store.size();
  return s;
}

void VdbMap::for_each_tile(const std::string& dir, const std::function<void(const VdbMap&)>& visit) {
  for (const std::string& t : tile_files(dir)) visit(load(t));
}

}  // namespace sylva::map
