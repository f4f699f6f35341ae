#pragma once
// The probabilistic occupancy + traversability map of D4.4 §4 on OpenVDB: two sparse,
// unbounded grids at one resolution, occupancy log-odds in fixed point (int16) and
// traversability log-odds (float). OpenVDB stays out of this header.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/point_cloud.hpp"
#include "sylva/map/config.hpp"
#include "sylva/map/simd.hpp"

namespace sylva::map {

// Occupancy log-odds are stored as round(l * kLogOddsScale) in an int16.
constexpr double kLogOddsScale = 2048.0;

enum class VoxelState : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };

struct IntegrationStats {
  std::size_t points = 0;       // points that cast a ray (within [min_range, inf))
  std::size_t hit_voxels = 0;   // voxels updated as occupied
  std::size_t free_voxels = 0;  // voxels updated as free (a hit in the same scan wins)
  std::size_t new_leaves = 0;   // 8^3 leaf nodes created
  std::size_t ray_steps = 0;    // voxels visited by the rays (before de-duplication)
  // Wall time of the phases, ms: ray casting into the blocks, merging the threads' blocks,
  // hit voxels (sort, eq. 19 means), applying the updates to the grids.
  double ms_rays = 0.0, ms_merge = 0.0, ms_hits = 0.0, ms_apply = 0.0;
};

struct OccupiedVoxel {
  Eigen::Vector3i key;
  Eigen::Vector3d center;
  float p_occupancy = 0.5f;
  float p_traversability = 0.5f;  // 0.5 where no point with a score fell into the voxel
  bool scored = false;            // a score was fused into the voxel
};

class VdbMap {
 public:
  explicit VdbMap(const MapConfig& config = {});
  ~VdbMap();
  VdbMap(VdbMap&&) noexcept;
  VdbMap& operator=(VdbMap&&) noexcept;

  // One scan, everything in the world frame: points, the sensor origin, and optionally one
  // traversability logit per point (empty: occupancy only). Every point within max_range adds
  // the hit update to its voxel, every voxel its ray crosses before it the miss update, each
  // voxel at most once per scan and a hit before a miss (D4.4 §4.2); points beyond max_range
  // carve free space up to max_range. Voxels with points get the mean of their logits
  // (eq. 17-19). Parallel over rays with TBB, same result for any thread count.
  IntegrationStats integrate(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                             const std::vector<float>& logits = {});

  // Voxel key (floor(p / voxel_size), as OctoMap) and voxel centre.
  Eigen::Vector3i key(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center(const Eigen::Vector3i& key) const;

  // Queries. Occupancy probability is 0.5 for unknown voxels; a voxel is occupied when
  // p > 0.5 (eq. 20). Traversability probability (eq. 20) is nullopt where no score was fused.
  VoxelState state(const Eigen::Vector3i& key) const;
  VoxelState state(const Eigen::Vector3d& p) const { return state(key(p)); }
  double occupancy_probability(const Eigen::Vector3d& p) const;
  std::optional<double> traversability_probability(const Eigen::Vector3d& p) const;
  // Fixed-point occupancy log-odds of a known voxel, nullopt if unknown.
  std::optional<std::int16_t> occupancy_logodds_fixed(const Eigen::Vector3i& key) const;
  // Traversable: occupied and p_traversability > 0.5 (§4.1).
  bool traversable(const Eigen::Vector3d& p) const;

  // All occupied voxels with their traversability probability, in the grid's (deterministic) order.
  std::vector<OccupiedVoxel> occupied_voxels() const;
  // The occupied voxels with keys in [lo, hi] (inclusive), column by column (x, then y, then z up):
  // a planner's window (navigation/cost_grid), without walking the whole map.
  std::vector<OccupiedVoxel> occupied_voxels(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const;
  // Every known voxel with its fixed-point occupancy log-odds.
  void for_each_known(const std::function<void(const Eigen::Vector3i&, std::int16_t)>& visit) const;
  std::size_t num_known() const;
  std::size_t num_occupied() const;
  double memory_mb() const;  // both grids, OpenVDB's memUsage()

  // OpenVDB .vdb with the grids "occupancy" and "traversability" and the config as metadata.
  // load() also opens a directory of tiles (write_tiles) as one map.
  void save(const std::string& path) const;
  static VdbMap load(const std::string& path);

  // Rolling window (MapConfig::window, issue 22; off when the radius is 0). move_window() sends
  // the tiles (128^3 voxels) whose nearest point lies farther than the radius from `sensor` to
  // tile files on disk (a temporary directory under TMPDIR until write_tiles); integrate() reads
  // back every tile its rays touch first, so memory plus disk always equal the unbounded map.
  // Queries, memory_mb() and the counts see the tiles in memory only.
  void move_window(const Eigen::Vector3d& sensor);
  bool windowed() const { return window_ != nullptr; }
  // Every tile in memory to disk too (it stays in memory), and all tile files into `dir`
  // (tile_X_Y_Z.vdb, each a sylva map file): the global map; integrating may go on. Returns the
  // number of tiles.
  std::size_t write_tiles(const std::string& dir);
  struct WindowStats {
    std::size_t tiles_on_disk = 0, tiles_written = 0, tiles_read = 0;  // writes and reads so far
  };
  WindowStats window_stats() const;
  // Each tile of a directory as a map of its own, one at a time (bounded memory).
  static void for_each_tile(const std::string& dir, const std::function<void(const VdbMap&)>& visit);

  // The ray walk and leaf updates on 8 rays at a time with AVX-512 or AVX2, or scalar; all give
  // the same map (sylva/map/simd.hpp). A new map takes default_simd_path() (SYLVA_SIMD, else the
  // fastest the CPU runs); set_simd() forces a path, capped at best_simd_path().
  void set_simd(SimdPath path);
  SimdPath simd() const;

  const MapConfig& config() const { return config_; }
  // Fixed-point updates derived from the config.
  std::int16_t hit_update() const { return hit_; }
  std::int16_t miss_update() const { return miss_; }
  std::int16_t clamp_min_fixed() const { return lo_; }
  std::int16_t clamp_max_fixed() const { return hi_; }

  struct Grids;    // the OpenVDB grids (src/map/grids.hpp)
  struct Scratch;  // per-thread ray blocks kept between scans (src/map/vdb_map.cpp)
  struct Window;   // the tiles on disk (src/map/window.hpp)

 private:
  // The tiles to their files, moved out of memory or (keep) copied.
  void write_tiles_out(const std::vector<Eigen::Vector3i>& tiles, bool keep);
  void read_tiles(const std::vector<Eigen::Vector3i>& tiles);

  MapConfig config_;
  std::int16_t hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0;
  std::unique_ptr<Grids> grids_;
  std::unique_ptr<Scratch> scratch_;
  std::unique_ptr<Window> window_;
};

// The D4.4 §1 "traversability classified point cloud": voxel centres with extras p_occ, p_trav
// and traversable (1/0).
PointCloud classified_cloud(const VdbMap& map);
PointCloud classified_cloud(const std::vector<OccupiedVoxel>& voxels);

}  // namespace sylva::map
