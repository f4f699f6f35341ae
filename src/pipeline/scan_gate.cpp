#include "sylva/pipeline/scan_gate.hpp"

#include <algorithm>
#include <cstdio>

#include "sylva/core/error.hpp"

namespace sylva::pipeline {

std::optional<PointCloud> ScanGate::admit(std::size_t k, const std::function<PointCloud(std::size_t)>& load) {
  try {
    return admit(k, load(k), "");
  } catch (const Error& e) {
    return admit(k, std::nullopt, e.message());
  }
}

std::optional<PointCloud> ScanGate::admit(std::size_t k, std::optional<PointCloud> scan, const std::string& load_error) {
  if (!scan) {
    skip(k, "unreadable", load_error);
    return std::nullopt;
  }
  remove_non_finite(*scan);
  if (scan->size() < kMinPoints) {
    skip(k, "too few points", std::to_string(scan->size()) + " finite points");
    return std::nullopt;
  }
  const double end = scan->stamp + (scan->has_time() ? double(*std::max_element(scan->time.begin(), scan->time.end())) : 0.0);
  if (!(end > last_end_)) {
    char d[96];
    std::snprintf(d, sizeof d, "ends at %.6f s, the previous scan at %.6f s", end, last_end_);
    skip(k, "not after the previous scan", d);
    return std::nullopt;
  }
  last_end_ = end;
  return scan;
}

void ScanGate::skip(std::size_t k, const std::string& reason, const std::string& detail) {
  warn_("scan " + std::to_string(k) + " skipped: " + reason + " (" + detail + ")");
  ++skipped_;
  ++by_reason_[reason];
  if (frames_.size() < 100) frames_.push_back(k);
}

nlohmann::json ScanGate::report() const {
  return {{"count", skipped_}, {"by_reason", by_reason_}, {"frames", frames_}};
}

void StretchWarning::frame(std::size_t k, double t, bool in, const std::string& detail) {
  if (in && !in_) {
    char at[96];
    std::snprintf(at, sizeof at, " at scan %zu (t = %.3f s)", k, t);
    warn_(what_ + at + detail + ": " + consequence_);
  }
  in_ = in;
  frames_ += in ? 1 : 0;
}

}  // namespace sylva::pipeline
