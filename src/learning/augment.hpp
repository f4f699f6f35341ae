#pragma once
// Training augmentation (D4.4 §3 training; issue 20's domain randomisation), none of it at inference:
// sensor-domain changes on the scan as the sensor saw it (rings, range noise, no-returns, density),
// then the extrinsic with a small tilt error, then yaw, flips, scale and point dropout in the base frame.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/learning/config.hpp"
#include "voxelize.hpp"

namespace sylva::learning {

// A training scan in the sensor frame, labels (sylva classes) and rings aligned with the points.
struct TrainScan {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint16_t> labels, rings;  // rings may be empty (ring-based changes skipped)
  SE3 T_base_lidar;
};

// Drops and perturbs points of `s` in place (sensor frame).
void sensor_augment(TrainScan& s, const SensorAugment& cfg, std::mt19937& rng);

// The scan in the network's frame (net_points' rule, plus the extrinsic's tilt error when `tilt`)
// and the geometric augmentation there; `labels` come back aligned with the points.
NetPoints augmented_net_points(const TrainScan& s, const NetConfig& net, const TrainConfig& cfg, bool tilt,
                               std::mt19937& rng, std::vector<std::uint16_t>& labels);

}  // namespace sylva::learning
