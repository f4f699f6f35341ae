#pragma once
// Simulated scans along a forest trail for the map tests: world-frame points in float
// coordinates (as the map casts them), the sensor origin, and the ground-truth traversability
// logits of the points (D4.4 eq. 17; NaN for classes without a score).
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/classes.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/world.hpp"

namespace sylva::test {

struct SimScans {
  std::vector<std::vector<Eigen::Vector3d>> points;
  std::vector<Eigen::Vector3d> origins;
  std::vector<std::vector<float>> logits;
};

// The point `s` metres along a polyline (clamped to its ends).
inline Eigen::Vector2d along_polyline(const std::vector<Eigen::Vector2d>& line, double s) {
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double d = (line[i + 1] - line[i]).norm();
    if (s <= d) return line[i] + (line[i + 1] - line[i]) * (s / std::max(d, 1e-9));
    s -= d;
  }
  return line.back();
}

// `stations` static scans, one per station along the first trail, 1 m above the ground:
// stations[i] is the distance along the trail in metres.
inline SimScans trail_scans(const sim::WorldConfig& config, const std::string& lidar, const std::vector<double>& stations) {
  const sim::World world = sim::generate_world(config);
  sim::Scene scene(world);
  const sim::LidarModel model = sim::lidar_model(lidar);
  SimScans out;
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const Eigen::Vector2d xy = along_polyline(world.trails.front(), stations[i]);
    const Eigen::Vector3d o(xy.x(), xy.y(), world.terrain.height(xy.x(), xy.y()) + 1.0);
    const SE3 T(SO3(), o);
    scene.set_time(0.1 * double(i));
    PointCloud c = sim::simulate_scan(scene, model, [&](double) { return T; }, 0.1 * double(i), 100 + i);
    std::vector<Eigen::Vector3d> pts;
    std::vector<float> scores;
    for (std::size_t j = 0; j < c.size(); ++j) {
      pts.push_back((T * c.xyz[j]).cast<float>().cast<double>());
      const auto t = traversability_target(c.label[j]);
      scores.push_back(t ? *t : std::nanf(""));
    }
    out.points.push_back(std::move(pts));
    out.origins.push_back(o.cast<float>().cast<double>());
    out.logits.push_back(map::score_logits(scores, 0.99));
  }
  return out;
}

}  // namespace sylva::test
