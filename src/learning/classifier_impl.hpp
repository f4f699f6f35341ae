#pragma once
// Shared by classifier.cpp and train.cpp (torch inside src/learning only).
#include <mutex>

#include <torch/torch.h>

#include "inference.hpp"
#include "kernel_map.hpp"
#include "network.hpp"
#include "sylva/learning/classifier.hpp"
#include "voxelize.hpp"

namespace sylva::learning {

struct Classifier::Impl {
  NetConfig cfg;
  mutable MinkUNet net;  // forward is non-const in torch
  FoldedNet folded;      // net's weights for predict(): refold() whenever they change
  explicit Impl(const NetConfig& c) : cfg(c), net(c) {}
  void refold() { folded = fold(*net); }

  // One scan's buffers, reused by the next (page faults cost ~6 us each here); one scan at a time.
  struct Scratch {
    VoxelScan vox;
    Pyramid pyramid;
    InferenceBuffers buf;
    std::vector<float> out, score;
    std::vector<std::uint8_t> label;
  };
  mutable Scratch scratch;
  mutable std::mutex mutex;
};

// A scan ready for the network: voxels, their pyramid (kernel maps cached per scale), features.
struct NetInput {
  VoxelScan vox;
  Pyramid pyramid;
  torch::Tensor feats;
};
NetInput prepare(const NetPoints& points, const std::uint16_t* labels, const NetConfig& cfg, int levels);

// The scan as the network of `cfg` reads it: base frame for the "ground" input, sensor frame for
// the "sensor" input (voxelize.hpp).
NetPoints net_points(const PointCloud& scan, const SE3& T_base_lidar, const NetConfig& cfg);
NetPoints net_points(std::vector<Eigen::Vector3f> xyz, const SE3& T_base_lidar, const NetConfig& cfg);

// Eval-mode prediction with the folded network. `logits` (optional): per point the raw
// traversability logit (NaN outside the range gate), before the temperature.
Classification predict(const Classifier::Impl& impl, const NetPoints& points, std::vector<float>* logits = nullptr);

}  // namespace sylva::learning
