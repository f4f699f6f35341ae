#pragma once
// Training of the traversability network in C++ (D4.4 §3): BCE with soft targets on the
// traversability logit + cross-entropy on the 4 classes, AdamW (constant lr as D4.4, or cosine),
// augmentation and sensor-domain randomisation (issue 20), train/val split by sequence,
// checkpoint/resume, progress line with loss and val mIoU, temperature calibration of model.pt.
#include <functional>
#include <string>
#include <vector>

#include "sylva/learning/config.hpp"
#include "sylva/eval/classification_metrics.hpp"

namespace sylva::learning {

struct TrainRun {
  std::vector<std::string> train_sequences, val_sequences;  // sylva sequence directories
  std::string out_dir;        // model.pt (best val), checkpoint.pt, optimizer.pt, state.json, log.csv
  bool resume = false;        // continue from out_dir's checkpoint
  bool progress = false;      // progress line on stderr
  NetConfig net;
  TrainConfig train;
};

// Temperature scaling of the traversability score on validation data (issue 20).
struct Calibration {
  double ece_before = 0, ece_after = 0;  // eval::ClassificationMetrics::ece at T = 1 and at T
  double temperature = 1.0;              // 1 when the ECE was within the limit
};

struct TrainResult {
  int iterations = 0;
  double first_loss = 0, last_loss = 0;  // mean of the first / last 10 % of iterations run now
  double seconds = 0;
  double best_val_miou = 0;
  eval::ClassificationMetrics val;  // at the last validation
  Calibration calibration;          // of model.pt (the best checkpoint), on the validation scans
};

TrainResult train(const TrainRun& run);

// Loads the frames of a sequence directory list, as (dir, index) pairs, every `stride`-th frame.
std::vector<std::pair<std::string, int>> sequence_frames(const std::vector<std::string>& dirs, int stride);

}  // namespace sylva::learning
