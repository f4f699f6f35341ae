#pragma once
// Per-point evaluation (D4.4 §5.2): 4-class confusion, IoU, mIoU; traversability accuracy
// (score > 0.5 vs target > 0.5); calibration of the traversability score (issue 20).
#include <array>
#include <cstdint>
#include <vector>

namespace sylva::eval {

struct ClassificationMetrics {
  static constexpr int kBins = 10;  // calibration bins of the score, [b / 10, (b + 1) / 10)
  std::array<std::array<std::uint64_t, 4>, 4> confusion{};  // [truth][predicted]
  std::uint64_t trav_correct = 0, trav_total = 0;
  // Non-traversable points (target <= 0.5) and those scored non-traversable (recall).
  std::uint64_t blocked_total = 0, blocked_found = 0;
  // Per score bin: points, sum of scores, sum of targets, points with target > 0.5.
  std::array<double, kBins> bin_count{}, bin_score{}, bin_target{}, bin_traversable{};
  // Adds points with truth != kIgnore / a finite target; predictions of kIgnore count as wrong.
  void add_labels(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& pred);
  void add_traversability(const std::vector<float>& target, const std::vector<float>& score);
  void merge(const ClassificationMetrics& o);
  double iou(int c) const;  // percent; NaN when the class is absent from truth and prediction
  double miou() const;      // mean over the classes with a defined IoU
  double traversability_accuracy() const;  // percent
  double non_traversable_recall() const;   // percent of the target-0 points scored <= 0.5
  // Expected calibration error over 10 equal-width score bins: sum_b n_b / N |mean score_b -
  // mean target_b|. The score estimates the soft target (D4.4 §3: ground 1, low vegetation 0.8,
  // obstacles 0), so `ece` compares with the target; `ece_binary` with the event target > 0.5.
  double ece() const;
  double ece_binary() const;
};

}  // namespace sylva::eval
