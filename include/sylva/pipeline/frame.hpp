#pragma once
// One frame on its way through the runner (ARCHITECTURE.md "Data flow"): one LiDAR sweep with a
// time per point, the IMU samples since the previous sweep, the camera images of the sweep, and
// what each stage adds to it. A stage reads what the stages before it wrote; frames move between
// threads, they are never copied.
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/odometry/degeneracy.hpp"

namespace sylva::grid {
class GridMap;
}

namespace sylva::pipeline {

// The stages of D4.4 Fig. 2 and Overcoming Nature Fig. 4, in pipeline order; the report's
// timing_ms keys (ARCHITECTURE.md) are their names.
enum class StageId : int { Read, Odometry, Redeskew, Segmentation, Fusion, Classification, Mapping, Grid, Count };
constexpr std::size_t kStageCount = std::size_t(StageId::Count);
const char* stage_name(StageId s);

// A camera image taken during the sweep, with what the segmentation back ends read.
struct CameraImage {
  int camera = 0;       // index into SourceInfo::cameras
  double stamp = 0.0;   // s, same clock as the scans
  fusion::CameraFrame images;
};

// The LiDAR-inertial odometry's per-frame diagnostics (frames.csv, report.json "icp", "imu").
struct OdometryDiagnostics {
  std::size_t keypoints = 0, correspondences = 0;
  int iterations = 0;
  double threshold = 0.0, beta = 0.0;
  bool imu_used = false, gravity_term = false, imu_gap = false;
  odometry::Degeneracy degeneracy;  // issue 24
};

struct Frame {
  std::size_t index = 0;             // scan index in the source
  PointCloud scan;                   // as read, finite points only, sensor frame (empty: moved to cloud)
  std::vector<std::uint32_t> scan_index;  // index in the file of each scan point; empty: all were finite
  std::size_t points_in_file = 0;
  std::vector<ImuSample> imu;        // samples after the previous frame's end up to this scan's end
  std::vector<CameraImage> images;

  // Poses (odometry stage): base poses at the first and the last point time, odometry world frame.
  bool posed = false;
  double t_start = 0.0, t_end = 0.0;
  SE3 T_start, T_end;
  std::optional<OdometryDiagnostics> odometry;

  // What the point stages consume: the scan re-deskewed to t_end and range-filtered (D4.4 §3),
  // sensor frame, every field kept; the scan itself when no poses exist. cloud_index[i] is the
  // index in `scan` of cloud point i (empty: the identity).
  PointCloud cloud;
  std::vector<std::uint32_t> cloud_index;

  // Camera fusion (Overcoming Nature §IV-A), per cloud point: sylva class (0: not seen) and
  // confidence; `fused` is the scan at the image time with its classes (sylva fuse writes it).
  std::vector<std::uint16_t> camera_classes;
  std::vector<float> camera_confidence;
  std::optional<PointCloud> fused;
  std::optional<fusion::FusionStats> fusion_stats;

  // Classification (D4.4 §3), per cloud point: traversability score (NaN outside the network's
  // range gate or without a class score) and the 4-class label (learning::Label4).
  std::vector<float> scores;
  std::vector<std::uint8_t> label4;
  struct NetworkTiming {
    double voxelize_and_maps = 0.0, network = 0.0;  // ms (bench/bench_learning.cpp phases)
  };
  std::optional<NetworkTiming> network_ms;

  // Mapping (D4.4 §4): the cloud in the world frame and the sensor origin.
  std::vector<Eigen::Vector3d> world;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::optional<double> map_memory_mb;  // sampled every 1000th frame (bounded-memory check)

  // Grid: the window after this frame's update, for observers that asked for a snapshot.
  std::shared_ptr<const grid::GridMap> grid_window;

  // Wall time per stage (ms) and when the frame entered the runner.
  std::array<double, kStageCount> ms{};
  std::chrono::steady_clock::time_point t_in;
};

}  // namespace sylva::pipeline
