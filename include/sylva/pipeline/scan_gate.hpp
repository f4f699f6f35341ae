#pragma once
// Scans a robot skips rather than stops on (issue 12): unreadable, (nearly) empty after the
// non-finite points are dropped, or not later than the scan before (duplicated, clock stepped
// back). Each skip is one warning (to the sink the runner gives) and is counted for report.json.
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/point_cloud.hpp"

namespace sylva::pipeline {

using WarningSink = std::function<void(const std::string&)>;

class ScanGate {
 public:
  explicit ScanGate(WarningSink warn) : warn_(std::move(warn)) {}
  // Fewer points than this cannot be registered (KISS-ICP needs a few hundred keypoints);
  // real scans have 10^4-10^5.
  static constexpr std::size_t kMinPoints = 100;

  // Loads scan k with `load` and checks it; nullopt (after a warning) when it is to be skipped.
  // Non-finite points are removed from the returned scan.
  std::optional<PointCloud> admit(std::size_t k, const std::function<PointCloud(std::size_t)>& load);
  // Same for a scan already loaded, or the sylva::Error message its loading threw.
  std::optional<PointCloud> admit(std::size_t k, std::optional<PointCloud> scan, const std::string& load_error);

  std::size_t skipped() const { return skipped_; }
  // {"count": n, "by_reason": {...}, "frames": [first 100 skipped indices]}
  nlohmann::json report() const;

 private:
  void skip(std::size_t k, const std::string& reason, const std::string& detail);

  WarningSink warn_;
  double last_end_ = -std::numeric_limits<double>::infinity();
  std::size_t skipped_ = 0;
  std::map<std::string, std::size_t> by_reason_;
  std::vector<std::size_t> frames_;
};

// One warning per run of consecutive frames in a condition the robot drives on through (an IMU
// gap: constant-velocity prediction; a degenerate registration: issue 24): "<what> at scan k (t =
// ... s)<detail>: <consequence>". Counts the frames.
class StretchWarning {
 public:
  StretchWarning(WarningSink warn, std::string what, std::string consequence)
      : warn_(std::move(warn)), what_(std::move(what)), consequence_(std::move(consequence)) {}
  void frame(std::size_t k, double t, bool in, const std::string& detail = "");
  std::size_t frames() const { return frames_; }

 private:
  WarningSink warn_;
  std::string what_, consequence_;
  bool in_ = false;
  std::size_t frames_ = 0;
};

}  // namespace sylva::pipeline
