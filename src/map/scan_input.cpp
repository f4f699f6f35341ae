#include "sylva/map/scan_input.hpp"

#include <algorithm>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/odometry/deskew.hpp"

namespace sylva::map {

std::pair<double, double> scan_time_span(const PointCloud& scan) {
  if (!scan.has_time()) return {scan.stamp, scan.stamp};
  const auto [lo, hi] = std::minmax_element(scan.time.begin(), scan.time.end());
  return {scan.stamp + double(*lo), scan.stamp + double(*hi)};
}

WorldScan world_scan(const PointCloud& scan_L, const SE3& T_base_lidar, const SE3& T_start, const SE3& T_end,
                     double min_range) {
  const auto [t_start, t_end] = scan_time_span(scan_L);
  const PointCloud scan_B = transformed(scan_L, T_base_lidar);
  const PointCloud d = odometry::redeskew(scan_B, T_start, t_start, T_end, t_end, min_range,
                                          std::numeric_limits<double>::infinity(), T_base_lidar.translation());
  WorldScan w;
  w.points.resize(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) w.points[i] = T_end * d.xyz[i];
  w.labels = d.label;
  w.origin = T_end * T_base_lidar.translation();
  return w;
}

SE3 pose_at(const std::vector<double>& stamps, const std::vector<SE3>& poses, double t) {
  if (stamps.empty() || stamps.size() != poses.size()) throw Error("pose_at needs a non-empty trajectory");
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return poses.front();
  if (it == stamps.end()) return poses.back();
  const std::size_t j = std::size_t(it - stamps.begin());
  const double span = stamps[j] - stamps[j - 1];
  return span > 0.0 ? interpolate(poses[j - 1], poses[j], (t - stamps[j - 1]) / span) : poses[j];
}

}  // namespace sylva::map
