#include "sylva/eval/classification_metrics.hpp"

#include <cmath>
#include <limits>


namespace sylva::eval {

void ClassificationMetrics::add_labels(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& pred) {
  for (std::size_t i = 0; i < truth.size() && i < pred.size(); ++i) {
    if (truth[i] >= 4) continue;
    if (pred[i] < 4) {
      ++confusion[truth[i]][pred[i]];
    } else {  // no prediction (out of range): a miss of the true class only
      ++confusion[truth[i]][(truth[i] + 1) % 4];
    }
  }
}

void ClassificationMetrics::add_traversability(const std::vector<float>& target, const std::vector<float>& score) {
  for (std::size_t i = 0; i < target.size() && i < score.size(); ++i) {
    if (!std::isfinite(target[i])) continue;
    ++trav_total;
    if (std::isfinite(score[i]) && (score[i] > 0.5f) == (target[i] > 0.5f)) ++trav_correct;
  }
}

void ClassificationMetrics::merge(const ClassificationMetrics& o) {
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) confusion[a][b] += o.confusion[a][b];
  trav_correct += o.trav_correct;
  trav_total += o.trav_total;
}

double ClassificationMetrics::iou(int c) const {
  std::uint64_t tp = confusion[c][c], fp = 0, fn = 0;
  for (int o = 0; o < 4; ++o) {
    if (o == c) continue;
    fp += confusion[o][c];
    fn += confusion[c][o];
  }
  const std::uint64_t d = tp + fp + fn;
  return d == 0 ? std::numeric_limits<double>::quiet_NaN() : 100.0 * double(tp) / double(d);
}

double ClassificationMetrics::miou() const {
  double sum = 0;
  int n = 0;
  for (int c = 0; c < 4; ++c)
    if (const double v = iou(c); std::isfinite(v)) sum += v, ++n;
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

double ClassificationMetrics::traversability_accuracy() const {
  return trav_total ? 100.0 * double(trav_correct) / double(trav_total) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace sylva::eval
