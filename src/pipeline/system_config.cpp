#include "sylva/pipeline/system_config.hpp"

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"

namespace sylva::pipeline {
namespace {

[[noreturn]] void bad(const std::string& key, const std::string& why) { throw Error("invalid config value: " + why, key); }

void validate_odometry(const odometry::OdometryConfig& c) {
  if (!(c.voxel_size > 0)) bad("odometry.voxel_size", "must be positive");
  if (c.max_points_per_voxel < 1) bad("odometry.max_points_per_voxel", "must be at least 1");
  if (!(c.min_range >= 0 && c.max_range > c.min_range)) bad("odometry.max_range", "must exceed min_range >= 0");
  if (!(c.initial_threshold > 0)) bad("odometry.initial_threshold", "must be positive");
  if (c.max_num_iterations < 1) bad("odometry.max_num_iterations", "must be at least 1");
  if (!(c.convergence_criterion > 0)) bad("odometry.convergence_criterion", "must be positive");
  if (c.imu_integration != "samples" && c.imu_integration != "average")
    bad("odometry.imu_integration", "must be samples or average");
  if (!(c.gravity > 0)) bad("odometry.gravity", "must be positive");
  if (!(c.max_imu_gap_s > 0)) bad("odometry.max_imu_gap_s", "must be positive");
  if (!(c.degeneracy_min_translation_ratio >= 0 && c.degeneracy_min_translation_ratio < 1))
    bad("odometry.degeneracy_min_translation_ratio", "must be in [0, 1)");
  if (!(c.degeneracy_min_rotation_ratio >= 0 && c.degeneracy_min_rotation_ratio < 1))
    bad("odometry.degeneracy_min_rotation_ratio", "must be in [0, 1)");
}

void validate_map(const map::MapConfig& c) {
  if (!(c.voxel_size > 0)) bad("map.voxel_size", "must be positive");
  if (!(c.min_range >= 0 && c.max_range > c.min_range)) bad("map.max_range", "must exceed min_range >= 0");
  if (!(c.prob_hit > 0.5 && c.prob_hit < 1)) bad("map.prob_hit", "must lie in (0.5, 1)");
  if (!(c.prob_miss > 0 && c.prob_miss < 0.5)) bad("map.prob_miss", "must lie in (0, 0.5)");
  if (!(c.clamp_min > 0 && c.clamp_min < 0.5)) bad("map.clamp_min", "must lie in (0, 0.5)");
  if (!(c.clamp_max > 0.5 && c.clamp_max < 1)) bad("map.clamp_max", "must lie in (0.5, 1)");
  if (!(c.score_clamp > 0.5 && c.score_clamp < 1)) bad("map.score_clamp", "must lie in (0.5, 1)");
  if (!(c.window.radius == 0 || c.window.radius >= c.max_range))
    bad("map.window.radius", "must be 0 (off) or at least map.max_range");
}

void validate_fusion(const fusion::FusionConfig& c, const fusion::SegmentationConfig& s) {
  if (!(c.min_depth >= 0)) bad("fusion.min_depth", "must not be negative");
  if (!(c.max_range > c.min_depth)) bad("fusion.max_range", "must exceed min_depth");
  if (!(c.min_confidence >= 0 && c.min_confidence <= 1)) bad("fusion.min_confidence", "must lie in [0, 1]");
  if (!(c.footprint_deg >= 0)) bad("fusion.footprint_deg", "must not be negative");
  if (s.backend != "ground-truth" && s.backend != "files" && s.backend != "opencv-dnn")
    bad("segmentation.backend", "must be ground-truth, files or opencv-dnn");
}

void validate_learning(const learning::NetConfig& n, const learning::TrainConfig& t) {
  if (n.channels.size() != 4) bad("network.channels", "must list 4 widths (one per scale)");
  for (int c : n.channels)
    if (c < 1) bad("network.channels", "widths must be positive");
  if (!(n.voxel_size > 0)) bad("network.voxel_size", "must be positive");
  if (!(n.max_range > n.min_range && n.min_range >= 0)) bad("network.max_range", "must exceed min_range >= 0");
  if (!(t.lr > 0)) bad("train.lr", "must be positive");
  if (t.iterations < 0) bad("train.iterations", "must not be negative");
  if (t.val_every < 1) bad("train.val_every", "must be at least 1");
}

}  // namespace

void validate(const SystemConfig& c) {
  validate_odometry(c.odometry);
  validate_learning(c.network, c.train);
  validate_map(c.map);
  validate_fusion(c.fusion, c.segmentation);
  grid::validate(c.grid);
  if (c.runner.queue_capacity < 1) bad("runner.queue_capacity", "must be at least 1");
}

SystemConfig load_system_config(const std::string& path) {
  SystemConfig c;
  if (!path.empty()) c = load_config<SystemConfig>(path);
  validate(c);
  return c;
}

std::string default_config_yaml() {
  return "# sylva: the full default configuration (sylva config). Every command reads this file with\n"
         "# --config; keep only the keys you change.\n" +
         to_yaml(SystemConfig{});
}

}  // namespace sylva::pipeline
