#pragma once
// Traversability network configuration (D4.4 §3), torch-free.
#include <string>
#include <vector>

namespace sylva::learning {

constexpr int kInFeatures = 3;  // 1, z / 2 m, range / 20 m: geometry only, no intensity
constexpr int kNumLabels = 4;   // ground, shrub, stem, canopy (D4.4 §5.2)

struct NetConfig {
  std::vector<int> channels = {16, 24, 32, 48};  // per scale; 3 stride-2 steps
  int head_width = 32;
  double voxel_size = 0.1;  // m
  double min_range = 0.5, max_range = 60.0;  // points outside get score NaN, label 255
  template <class V>
  void visit(V& v) {
    v("channels", channels); v("head_width", head_width); v("voxel_size", voxel_size);
    v("min_range", min_range); v("max_range", max_range);
  }
};

struct TrainConfig {
  double lr = 1e-3, weight_decay = 1e-4;  // AdamW, constant (D4.4 §3)
  int iterations = 2000;
  int val_every = 250;       // validation (and checkpoint) period in iterations
  int val_scans = 12;        // validation scans per check (spread over the val sequences)
  int frame_stride = 1;      // use every n-th scan of the training sequences
  double sem_weight = 1.0;   // cross-entropy weight beside the BCE traversability loss
  double max_rotation = 3.14159265358979;  // augmentation: yaw in [-a, a]
  double scale_jitter = 0.05, dropout = 0.1;  // scale in [1-s, 1+s]; drop this fraction of points
  bool flips = true;
  unsigned seed = 1;
  template <class V>
  void visit(V& v) {
    v("lr", lr); v("weight_decay", weight_decay); v("iterations", iterations); v("val_every", val_every);
    v("val_scans", val_scans); v("frame_stride", frame_stride); v("sem_weight", sem_weight);
    v("max_rotation", max_rotation); v("scale_jitter", scale_jitter); v("dropout", dropout); v("flips", flips);
    v("seed", seed);
  }
};

}  // namespace sylva::learning
