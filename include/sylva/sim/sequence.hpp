#pragma once
// Presets and `sylva simulate`: world + platform trajectory + sensors -> a sylva
// sequence directory with ground truth (docs/formats.md).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/sim/camera.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/imu.hpp"
#include "sylva/sim/trajectory.hpp"
#include "sylva/sim/world.hpp"

namespace sylva::sim {

struct Preset {
  std::string name;
  Platform platform = Platform::Ugv;
  WorldConfig world;
  TrajectoryConfig trajectory;
  std::string lidar;        // lidar_model() name
  double imu_rate_hz = 200.0;
  ImuNoise imu_noise;
  SE3 T_base_lidar, T_base_imu, T_base_camera;  // camera: optical frame
  CameraModel camera;
  double robot_height_m = 1.0;                  // for the traversable ground truth
  double footprint_length_m = 1.0, footprint_width_m = 0.7;
  std::vector<BodyBox> body;  // the platform as its LiDAR sees it (base frame)
  bool self_returns = false;  // whether scans carry returns from `body` (SimulateOptions can override)
};

// backpack-forest, ugv-trail, harvester, ugv-meadow; throws sylva::Error naming the presets.
Preset preset(const std::string& name);
std::vector<std::string> preset_names();

struct SimulateOptions {
  std::string preset = "ugv-trail";
  int frames = 100;
  std::uint64_t seed = 1;
  bool camera = false;
  std::string lidar;  // overrides the preset's model when set
  bool loop = false;   // drive the trail there and back (TrajectoryConfig::loop)
  // Domain randomisation of the mounting (issue 20): the LiDAR this high above the ground under
  // the base (0: the preset's), pitched down by this angle; self-returns on/off (-1: the preset's).
  double mount_height_m = 0.0, mount_pitch_deg = 0.0;
  int self_returns = -1;
  std::string out;
};

struct SimulateSummary {
  int frames = 0;
  std::size_t points = 0, imu_samples = 0, images = 0;
  double duration_s = 0.0, path_length_m = 0.0;
  double world_s = 0.0, lidar_s = 0.0, camera_s = 0.0, total_s = 0.0;  // wall time per step
};

// Writes the sequence to options.out atomically (a sibling temp directory renamed
// into place). progress(k, frames) is called after each frame when set.
SimulateSummary simulate_sequence(const SimulateOptions& options,
                                  const std::function<void(int, int)>& progress = {});

}  // namespace sylva::sim
