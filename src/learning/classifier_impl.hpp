#pragma once
// Shared by classifier.cpp and train.cpp (torch inside src/learning only).
#include <torch/torch.h>

#include "kernel_map.hpp"
#include "network.hpp"
#include "sylva/learning/classifier.hpp"
#include "voxelize.hpp"

namespace sylva::learning {

struct Classifier::Impl {
  NetConfig cfg;
  mutable MinkUNet net;  // forward is non-const in torch
  explicit Impl(const NetConfig& c) : cfg(c), net(c) {}
};

// A scan ready for the network: voxels, their pyramid (kernel maps cached per scale), features.
struct NetInput {
  VoxelScan vox;
  Pyramid pyramid;
  torch::Tensor feats;
};
NetInput prepare(const std::vector<Eigen::Vector3f>& points, const std::uint16_t* labels, const NetConfig& cfg,
                 int levels);

std::vector<Eigen::Vector3f> to_float_points(const PointCloud& scan);

// Eval-mode prediction of points (sensor frame).
Classification predict(const Classifier::Impl& impl, const std::vector<Eigen::Vector3f>& points);

}  // namespace sylva::learning
