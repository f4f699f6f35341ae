#pragma once
// What the map integrates per scan: points and sensor origin in the world frame (D4.4 §3-4).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::map {

struct WorldScan {
  std::vector<Eigen::Vector3d> points;  // world frame
  std::vector<std::uint16_t> labels;    // class per point, empty if the scan has none
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // sensor at the scan end, world frame
};

// D4.4 §3: a LiDAR-frame scan (per-point time relative to stamp) re-deskewed with the base
// poses T_start at its first and T_end at its last point time by se(3) interpolation, points
// closer than min_range to the sensor dropped, then moved to the world frame.
WorldScan world_scan(const PointCloud& scan_L, const SE3& T_base_lidar, const SE3& T_start, const SE3& T_end,
                     double min_range);

// First and last absolute point time of a scan (stamp for a scan without times).
std::pair<double, double> scan_time_span(const PointCloud& scan);

// Pose at t by se(3) interpolation between the samples around it (held at the ends).
SE3 pose_at(const std::vector<double>& stamps, const std::vector<SE3>& poses, double t);

}  // namespace sylva::map
