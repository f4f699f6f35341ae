#pragma once
// Spinning and non-repetitive LiDAR models with real specs, cast into a Scene
// while the platform moves: every point has its own acquisition time and the
// sensor pose at that time, so scans are skewed exactly by the motion (issue 3).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {

struct LidarModel {
  std::string name;                    // "vlp16", "os1-64", "os1-64-2048", "os1-128", "xt32", "mid360"
  std::vector<double> elevation_deg;   // per ring, ring 0 = lowest... as the sensor numbers them
  int columns = 1024;                  // firings per revolution (spinning sensors)
  double rate_hz = 10.0;
  double min_range = 0.3, max_range = 120.0;
  double range_noise_std = 0.02;       // m, 1 sigma
  double beam_divergence_rad = 0.0025; // full angle; drives mixed returns at edges
  double dropout = 0.01;               // probability a valid return is lost
  // max_range is the datasheet range at 80 % reflectivity; a weaker echo is lost
  // sooner: detection range = max_range * sqrt(rho |cos(incidence)| / 0.8) (echo ~ rho cos / r^2).
  bool range_by_reflectivity = true;
  bool non_repetitive = false;         // Livox Mid-360: rosette-like pattern, points_per_scan below
  int points_per_scan = 0;             // non-repetitive sensors
};

// The robot's own body as the sensor sees it (issue 20: self-returns): boxes fixed to the base,
// axis-aligned there, and the sensor's extrinsic. A beam that meets a box closer than the scene
// returns from it with class 0 (unknown; RELLIS-3D labels its robot's returns void) or, closer
// than min_range, is blocked.
struct BodyBox {
  Eigen::Vector3d lo, hi;  // base frame corners
};
struct SelfBody {
  std::vector<BodyBox> boxes;
  SE3 T_base_lidar;
  double reflectivity = 0.3;  // painted metal, diffuse
};

// Throws sylva::Error for an unknown name; names() lists them.
LidarModel lidar_model(const std::string& name);
std::vector<std::string> lidar_model_names();

// One sweep starting at t_start and lasting 1 / rate_hz. sensor_pose(t) is
// T_world_sensor at time t. Points are in the sensor frame at their own time
// (not deskewed), with intensity, time (relative to t_start, stamp = t_start),
// ring, and label; no-returns are omitted. Deterministic for a given seed.
// scene.set_time() must have been called for the sweep (dynamic objects).
// `body` (optional) adds self-returns.
PointCloud simulate_scan(const Scene& scene, const LidarModel& model,
                         const std::function<SE3(double)>& sensor_pose, double t_start, std::uint64_t seed,
                         const SelfBody* body = nullptr);

}  // namespace sylva::sim
