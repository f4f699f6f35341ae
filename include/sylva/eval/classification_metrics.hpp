#pragma once
// Per-point evaluation (D4.4 §5.2): 4-class confusion, IoU, mIoU; traversability accuracy
// (score > 0.5 vs target > 0.5).
#include <array>
#include <cstdint>
#include <vector>

namespace sylva::eval {

struct ClassificationMetrics {
  std::array<std::array<std::uint64_t, 4>, 4> confusion{};  // [truth][predicted]
  std::uint64_t trav_correct = 0, trav_total = 0;
  // Adds points with truth != kIgnore / a finite target; predictions of kIgnore count as wrong.
  void add_labels(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& pred);
  void add_traversability(const std::vector<float>& target, const std::vector<float>& score);
  void merge(const ClassificationMetrics& o);
  double iou(int c) const;  // percent; NaN when the class is absent from truth and prediction
  double miou() const;      // mean over the classes with a defined IoU
  double traversability_accuracy() const;  // percent
};

}  // namespace sylva::eval
