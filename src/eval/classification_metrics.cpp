#include "sylva/eval/classification_metrics.hpp"

#include <algorithm>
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
    const bool scored = std::isfinite(score[i]);
    if (scored && (score[i] > 0.5f) == (target[i] > 0.5f)) ++trav_correct;
    if (target[i] <= 0.5f) ++blocked_total, blocked_found += scored && score[i] <= 0.5f;
    if (!scored) continue;  // no score: counted wrong above, no calibration bin
    const int b = std::clamp(int(score[i] * kBins), 0, kBins - 1);
    bin_count[b] += 1, bin_score[b] += score[i], bin_target[b] += target[i];
    bin_traversable[b] += target[i] > 0.5f;
  }
}

void ClassificationMetrics::merge(const ClassificationMetrics& o) {
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) confusion[a][b] += o.confusion[a][b];
  trav_correct += o.trav_correct;
  trav_total += o.trav_total;
  blocked_total += o.blocked_total;
  blocked_found += o.blocked_found;
  for (int b = 0; b < kBins; ++b) {
    bin_count[b] += o.bin_count[b], bin_score[b] += o.bin_score[b];
    bin_target[b] += o.bin_target[b], bin_traversable[b] += o.bin_traversable[b];
  }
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

double ClassificationMetrics::non_traversable_recall() const {
  return blocked_total ? 100.0 * double(blocked_found) / double(blocked_total) : std::numeric_limits<double>::quiet_NaN();
}

namespace {

double calibration_error(const ClassificationMetrics& m, const std::array<double, ClassificationMetrics::kBins>& hits) {
  double n = 0, e = 0;
  for (int b = 0; b < ClassificationMetrics::kBins; ++b) n += m.bin_count[b];
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  for (int b = 0; b < ClassificationMetrics::kBins; ++b)
    if (m.bin_count[b] > 0) e += std::abs(m.bin_score[b] - hits[b]) / n;  // n_b / N |mean s - mean t|
  return e;
}

}  // namespace

double ClassificationMetrics::ece() const { return calibration_error(*this, bin_target); }
double ClassificationMetrics::ece_binary() const { return calibration_error(*this, bin_traversable); }

}  // namespace sylva::eval
