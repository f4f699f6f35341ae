#pragma once
// Training of the traversability network in C++ (D4.4 §3): BCE with soft targets on the
// traversability logit + cross-entropy on the 4 classes, AdamW constant lr, augmentation,
// train/val split by sequence, checkpoint/resume, progress line with loss and val mIoU.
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

struct TrainResult {
  int iterations = 0;
  double first_loss = 0, last_loss = 0;  // mean of the first / last 10 % of iterations run now
  double seconds = 0;
  double best_val_miou = 0;
  eval::ClassificationMetrics val;  // at the last validation
};

TrainResult train(const TrainRun& run);

// Loads the frames of a sequence directory list, as (dir, index) pairs, every `stride`-th frame.
std::vector<std::pair<std::string, int>> sequence_frames(const std::vector<std::string>& dirs, int stride);

}  // namespace sylva::learning
