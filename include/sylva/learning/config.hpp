#pragma once
// Traversability network configuration (D4.4 §3), torch-free.
#include <string>
#include <vector>

namespace sylva::learning {

constexpr int kInFeatures = 3;  // geometry only, no intensity (src/learning/voxelize.hpp)
constexpr int kNumLabels = 4;   // ground, shrub, stem, canopy (D4.4 §5.2)

struct NetConfig {
  std::vector<int> channels = {16, 24, 32, 48};  // per scale; 3 stride-2 steps
  int head_width = 32;
  double voxel_size = 0.1;  // m
  double min_range = 0.5, max_range = 60.0;  // points outside get score NaN, label 255
  // Input features: "ground" (base frame, height above the scan's ground estimate, horizontal
  // distance; issue 20) or "sensor" (sensor frame z and range, issue 5; models without the key).
  std::string input = "ground";
  // Score = sigmoid(logit / temperature): set by training's calibration on validation data.
  double temperature = 1.0;
  template <class V>
  void visit(V& v) {
    v("channels", channels); v("head_width", head_width); v("voxel_size", voxel_size);
    v("min_range", min_range); v("max_range", max_range); v("input", input);
  }
};

// Sensor-domain randomisation of the training scans (issue 20): each applies to a scan with the
// probability given, costs nothing at inference and leaves labels aligned with their points.
struct SensorAugment {
  double ring_thinning = 0.25;   // keep every 2nd or 4th ring (a 64-beam scan as a 32 / 16-beam one)
  double beam_dropout = 0.3;     // drop up to 30 % of the rings, chosen at random
  double range_noise = 0.5;      // extra range noise, sigma up to 3 cm, along the ray
  double far_dropout = 0.4;      // no-returns growing with range: p = a (r / 60 m)^2, a up to 0.8
  double sector_dropout = 0.3;   // 1-3 azimuth sectors of 10-60 deg without returns
  double density = 0.3;          // keep 40-100 % of the points at random
  double tilt_deg = 3.0;         // extrinsic error: roll and pitch uniform in [-t, t] (every scan)
  template <class V>
  void visit(V& v) {
    v("ring_thinning", ring_thinning); v("beam_dropout", beam_dropout); v("range_noise", range_noise);
    v("far_dropout", far_dropout); v("sector_dropout", sector_dropout); v("density", density);
    v("tilt_deg", tilt_deg);
  }
};

struct TrainConfig {
  double lr = 1e-3, weight_decay = 1e-4;  // AdamW (D4.4 §3)
  std::string lr_schedule = "constant";   // "constant" (D4.4 §3) or "cosine" (to lr_min at the end)
  double lr_min = 5e-5;
  int iterations = 2000;
  int val_every = 250;       // validation (and checkpoint) period in iterations
  int val_scans = 12;        // validation scans per check (spread over the val sequences)
  int frame_stride = 1;      // use every n-th scan of the training sequences
  double sem_weight = 1.0;   // cross-entropy weight beside the BCE traversability loss
  double max_rotation = 3.14159265358979;  // augmentation: yaw in [-a, a]
  double scale_jitter = 0.05, dropout = 0.1;  // scale in [1-s, 1+s]; drop this fraction of points
  bool flips = true;
  SensorAugment sensor;      // sensor-domain randomisation; `sensor_augment: false` turns it off
  bool sensor_augment = true;
  double calibration_ece = 0.05;  // fit a temperature on validation data when the ECE is above this
  unsigned seed = 1;
  template <class V>
  void visit(V& v) {
    v("lr", lr); v("weight_decay", weight_decay); v("lr_schedule", lr_schedule); v("lr_min", lr_min);
    v("iterations", iterations); v("val_every", val_every);
    v("val_scans", val_scans); v("frame_stride", frame_stride); v("sem_weight", sem_weight);
    v("max_rotation", max_rotation); v("scale_jitter", scale_jitter); v("dropout", dropout); v("flips", flips);
    v("sensor", sensor); v("sensor_augment", sensor_augment); v("calibration_ece", calibration_ece);
    v("seed", seed);
  }
};

}  // namespace sylva::learning
