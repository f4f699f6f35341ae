#pragma once
// The traversability classifier (D4.4 §3): per-point traversability score in [0, 1] and a 4-class
// label from the sparse MinkUNet. Torch-free interface; libtorch stays inside src/learning.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/learning/config.hpp"

namespace sylva::learning {

struct Classification {
  std::vector<float> score;          // per point, NaN outside the range gate
  std::vector<std::uint8_t> label;   // per point Label4, kIgnore outside the range gate
  int voxels = 0;
  // Phases (bench/bench_learning.cpp): voxelisation, kernel maps of all scales, network,
  // voxel-to-point scores; total is wall time from points to per-point scores.
  double voxelize_ms = 0, maps_ms = 0, network_ms = 0, scores_ms = 0, total_ms = 0;
};

class Classifier {
 public:
  explicit Classifier(const NetConfig& cfg = {});  // random weights
  ~Classifier();
  Classifier(Classifier&&) noexcept;
  Classifier& operator=(Classifier&&) noexcept;
  static Classifier load(const std::string& path);  // throws sylva::Error
  void save(const std::string& path) const;         // atomic
  // Points in the sensor frame (only xyz is read: no intensity); T_base_lidar is the source's
  // extrinsic (SourceInfo::T_base_lidar): the network reads the scan in the base frame, so that
  // the sensor's mounting height and tilt do not change its input (issue 20). Models of the
  // "sensor" input (issue 5) ignore it.
  Classification classify(const PointCloud& scan, const SE3& T_base_lidar = SE3()) const;
  const NetConfig& config() const;
  std::int64_t parameter_count() const;
  std::string summary() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Single-threaded torch/OpenBLAS so the TBB kernels own the cores (docs/performance-notes.md).
void configure_threads();

}  // namespace sylva::learning
