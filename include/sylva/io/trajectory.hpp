#pragma once
// Trajectories: TUM (`t tx ty tz qx qy qz qw` per line) and KITTI (12 numbers per
// line, the top 3x4 of the pose matrix, row-major; times in a separate file).
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/lie.hpp"

namespace sylva::io {

struct Trajectory {
  std::vector<double> stamps;  // seconds; for KITTI without times: 0, 1, 2, ... (frame index)
  std::vector<SE3> poses;      // world <- body
  std::size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
};

Trajectory read_tum(const std::string& path);
Trajectory parse_tum(std::string_view text, const std::string& source);
void write_tum(const std::string& path, const Trajectory& traj);

// `times_path` (KITTI times.txt, one stamp per line) is optional; its line count
// must match the poses.
Trajectory read_kitti_poses(const std::string& path, const std::string& times_path = {});
// KITTI times.txt: one stamp (s) a line, non-decreasing.
std::vector<double> read_kitti_times(const std::string& times_path);
Trajectory parse_kitti_poses(std::string_view text, const std::string& source);
void write_kitti_poses(const std::string& path, const Trajectory& traj);

// Length along the positions, metres.
double path_length(const Trajectory& traj);
// The pose at t by se(3) interpolation between the samples around it, held at the ends. Throws
// sylva::Error for an empty trajectory.
SE3 pose_at(const Trajectory& traj, double t);

}  // namespace sylva::io
