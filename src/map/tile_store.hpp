#pragma once
// The window's tiles on disk (internal, issue 22): one sylva map file per tile of 128^3 voxels
// (one level-1 internal node of the VDB tree), named by the tile's index (voxel key >> 7). The
// store lives in a fresh directory under the system's temporary directory (TMPDIR) until
// move_to() hands the files over to an output directory; a store still in its temporary
// directory removes it when destroyed.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/key_table.hpp"
#include "sylva/core/voxel_key.hpp"

namespace sylva::map {

constexpr int kTileLog2 = 7;  // 128 voxels a side: the level-1 node of Tree4<int16, 5, 4, 3>
constexpr int kTileVoxels = 1 << kTileLog2;

// Tile index of a voxel key (floor division, negative keys too).
inline VoxelKey tile_of(const VoxelKey& k) { return {k.x() >> kTileLog2, k.y() >> kTileLog2, k.z() >> kTileLog2}; }

// The tile files of a directory (tile_*.vdb), sorted by name.
std::vector<std::string> tile_files(const std::string& dir);

class TileStore {
 public:
  TileStore() = default;
  TileStore(const TileStore&) = delete;
  TileStore& operator=(const TileStore&) = delete;
  ~TileStore();

  bool on_disk(const VoxelKey& tile) const { return table_.size() > 0 && table_.find(pack_key(tile)) >= 0; }
  std::size_t size() const { return table_.size(); }
  // The file of a tile (the temporary directory is made on first use); wrote() records it.
  std::string path(const VoxelKey& tile);
  void wrote(const VoxelKey& tile);
  // Moves every tile file into `dir` (made if missing; tile files already there are removed),
  // which becomes the store's directory.
  void move_to(const std::string& dir);
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool temporary_ = false;
  KeyTable table_;  // the tiles on disk
};

}  // namespace sylva::map
