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
  void save(const std::string& path) const;
  static VdbMap load(const std::string& path);

  // Ray casting on 8 rays at a time with AVX-512 where the CPU has it (the default), else the
  // scalar walk; both carve the same voxels. simd(): whether the AVX-512 walk is in use.
  void set_simd(bool on);
  bool simd() const;

  const MapConfig& config() const { return config_; }
  // Fixed-point updates derived from the config.
  std::int16_t hit_update() const { return hit_; }
  std::int16_t miss_update() const { return miss_; }
  std::int16_t clamp_min_fixed() const { return lo_; }
  std::int16_t clamp_max_fixed() const { return hi_; }

  struct Grids;    // the OpenVDB grids (src/map/grids.hpp)
  struct Scratch;  // per-thread ray blocks kept between scans (src/map/vdb_map.cpp)

 private:
  MapConfig config_;
  std::int16_t hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0;
  std::unique_ptr<Grids> grids_;
  std::unique_ptr<Scratch> scratch_;
};

// The D4.4 §1 "traversability classified point cloud": voxel centres with extras p_occ, p_trav
// and traversable (1/0).
PointCloud classified_cloud(const VdbMap& map);

}  // namespace sylva::map
