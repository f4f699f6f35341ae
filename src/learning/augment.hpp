#pragma once
// Training augmentation (D4.4 §3 training): yaw rotation, flips, scaling, point dropout.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "sylva/learning/config.hpp"

namespace sylva::learning {

// Transforms points in place and drops a random fraction (labels kept aligned).
void augment(std::vector<Eigen::Vector3f>& points, std::vector<std::uint16_t>& labels, const TrainConfig& cfg,
             std::mt19937& rng);

}  // namespace sylva::learning
