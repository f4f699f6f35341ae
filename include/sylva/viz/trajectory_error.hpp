#pragma once
// The ground truth drawn with the estimate: truth moved into the estimate's frame and the
// position error along the path (report.html's "trajectory error over distance").
#include <optional>
#include <vector>

#include "sylva/io/trajectory.hpp"

namespace sylva::viz {

struct AlignedTruth {
  io::Trajectory truth;          // associated ground-truth poses in the estimate's frame
  std::vector<double> distance_m;  // path length along the truth at each associated pose
  std::vector<double> error_m;     // ||p_est - p_truth|| after the alignment
  bool se3_aligned = false;        // false: anchored at the first pose (path too short to align)
  SE3 truth_to_estimate;           // moves the truth's world frame onto the estimate's (the alignment)
  SE3 truth_to_estimate_at_start;  // the same from the first associated pose alone (as `sylva run` anchors its grid)
};

// SE(3) Umeyama alignment (as report.json's ATE), or the first pose's transform where the path
// cannot be aligned (a standing start); nullopt when no stamps associate.
std::optional<AlignedTruth> align_truth(const io::Trajectory& gt, const io::Trajectory& est);

}  // namespace sylva::viz
