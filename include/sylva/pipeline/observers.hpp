#pragma once
// The observers the commands attach to the runner: what the run produced (trajectory, timing,
// per-frame files) and its evaluation against the truth a source has (src/eval does the counting;
// these hand it the frames). Each adds its block to report.json in finish() (ARCHITECTURE.md
// "report.json"); each keeps bounded state or writes per-frame files as it goes.
#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sylva/eval/classification_metrics.hpp"
#include "sylva/eval/grid_truth.hpp"
#include "sylva/eval/voxel_accuracy.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

// The estimated trajectory (base pose at each scan end) and the odometry's per-frame diagnostics;
// report "odometry" (against the source's scan-end truth), "icp", "imu".
class TrajectoryRecorder : public Observer {
 public:
  // evaluate: compare with the source's scan-end truth (not when the poses are that truth).
  TrajectoryRecorder(const SourceInfo& source, bool evaluate) : source_(source), evaluate_(evaluate) {}
  void observe(const Frame& f) override;
  void finish(nlohmann::json& report) override;
  const io::Trajectory& trajectory() const { return trajectory_; }
  // Per trajectory pose with odometry diagnostics (issue 24): the registration's covariance.
  const std::vector<odometry::Matrix6d>& covariances() const { return covariances_; }
  // frames.csv (docs/formats.md): what a user checks when a run goes wrong.
  const std::string& frames_csv() const { return csv_; }
  // Warnings of the last finish() (no metrics: e.g. a path too short to align).
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  const SourceInfo& source_;
  bool evaluate_;
  io::Trajectory trajectory_;
  std::string csv_;
  std::size_t gravity_frames_ = 0, iterations_ = 0, diagnosed_ = 0, degenerate_frames_ = 0;
  std::vector<double> translation_ratios_;         // of the assessed frames (report's distribution)
  std::vector<odometry::Matrix6d> covariances_;    // per pose, for the Odometry messages
  std::vector<std::string> notes_;
};

// timing_ms per stage that ran, total per frame, hz, RSS and map size every 1000 frames.
class TimingRecorder : public Observer {
 public:
  explicit TimingRecorder(std::vector<StageId> stages) : stages_(std::move(stages)) {}
  void observe(const Frame& f) override;
  void finish(nlohmann::json& report) override;

 private:
  std::vector<StageId> stages_;
  std::array<std::vector<double>, kStageCount> ms_;
  std::vector<double> total_, network_prepare_, network_run_, rss_every_1000_, map_mb_every_1000_;
  std::size_t frames_ = 0;
};

// Per-point 4-class IoU and traversability accuracy (D4.4 §5.2) against the cloud's labels,
// within the network's range gate; report "classification".
class ClassificationEvaluator : public Observer {
 public:
  void observe(const Frame& f) override;
  void finish(nlohmann::json& report) override;
  bool used() const { return used_; }
  const eval::ClassificationMetrics& metrics() const { return metrics_; }

 private:
  eval::ClassificationMetrics metrics_;
  bool used_ = false;
};

// Voxel traversability accuracy of the map against the labelled points (report "map").
class VoxelEvaluator : public Observer {
 public:
  explicit VoxelEvaluator(const map::VdbMap& map) : map_(map), votes_(map.config().voxel_size) {}
  void observe(const Frame& f) override;
  void finish(nlohmann::json&) override {}
  bool used() const { return labelled_scans_ > 0; }
  eval::VoxelAccuracy evaluate(const std::vector<map::OccupiedVoxel>& occupied) const { return votes_.evaluate(occupied); }

 private:
  const map::VdbMap& map_;
  eval::VoxelLabelVotes votes_;
  std::size_t labelled_scans_ = 0;
};

// The grid metrics of Overcoming Nature §VI-B: needs the grid stage's window snapshots
// (GridStage::snapshot_layers(eval::GridTruth::recorded_layers())) and the simulator's poses.
class GridEvaluator : public Observer {
 public:
  GridEvaluator(std::unique_ptr<eval::GridTruth> truth, const SourceInfo& source, double min_range);
  void observe(const Frame& f) override;
  void finish(nlohmann::json& report) override;
  // After finish(): the recorded layers and truth masks (outputs write them as DIR/map/).
  const std::optional<eval::GridTruthResult>& result() const { return result_; }

 private:
  std::unique_ptr<eval::GridTruth> truth_;
  const SourceInfo& source_;
  double min_range_;
  std::optional<double> t_first_;
  double t_last_ = 0.0;
  std::optional<eval::GridTruthResult> result_;
};

// Camera fusion totals (report "fusion"): points projected, in view, occluded, rejected, classes,
// agreement with the point labels.
class FusionRecorder : public Observer {
 public:
  void observe(const Frame& f) override;
  void finish(nlohmann::json& report) override;
  std::size_t fused_frames() const { return frames_; }

 private:
  fusion::FusionStats sum_;
  double agreement_ = 0.0;
  std::array<std::size_t, 16> histogram_{};
  std::size_t frames_ = 0;
};

// A function per frame (per-frame outputs, progress).
class FrameCallback : public Observer {
 public:
  explicit FrameCallback(std::function<void(const Frame&)> f) : f_(std::move(f)) {}
  void observe(const Frame& f) override { f_(f); }

 private:
  std::function<void(const Frame&)> f_;
};

}  // namespace sylva::pipeline
