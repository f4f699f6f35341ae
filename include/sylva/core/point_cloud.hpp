#pragma once
// A LiDAR sweep or any point set, structure-of-arrays (docs/DECISIONS.md):
// each field is its own contiguous array so a stage touches only what it needs
// (ICP reads xyz, deskew reads time, mapping reads label), and a field that a
// source lacks is simply an empty array rather than a sentinel per point.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"

namespace sylva {

// A named per-point value a reader found beyond the standard fields
// (PLY `range`, LAS `treeID` extra bytes, LAS return number, ...).
struct ExtraField {
  std::string name;
  std::vector<double> values;
};

struct PointCloud {
  // Metres, in the frame the source gives (sensor frame for scans). Double so
  // that georeferenced LAS coordinates keep millimetres (float keeps ~6 cm at 1e6 m).
  std::vector<Eigen::Vector3d> xyz;
  std::vector<float> intensity;  // empty if the source has none
  // Per-point time in seconds relative to `stamp` (empty if the source has none).
  std::vector<float> time;
  std::vector<std::uint16_t> ring;   // laser/beam index, empty if unknown
  std::vector<std::uint16_t> label;  // class id, empty if unlabelled
  std::vector<ExtraField> extras;
  double stamp = 0.0;  // seconds; reference time of `time`

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
  bool has_time() const { return !time.empty(); }
  bool has_ring() const { return !ring.empty(); }
  bool has_label() const { return !label.empty(); }

  // nullptr if there is no extra field of that name.
  const ExtraField* extra(const std::string& name) const;
  ExtraField* extra(const std::string& name);
  // Adds (or returns the existing) extra field, sized to size().
  ExtraField& add_extra(const std::string& name);

  void reserve(std::size_t n);
  // Throws sylva::Error when a non-empty field differs in length from xyz.
  void check_consistent(const std::string& context = {}) const;
  // Names of the fields present, in a fixed order: x y z intensity time ring label extras...
  std::vector<std::string> field_names() const;
};

// The points at `indices` with all their fields (slicing).
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices);
// Keeps the points for which keep[i] is true.
PointCloud select(const PointCloud& cloud, const std::vector<bool>& keep);
// Applies T to every point (in place / copy).
void transform(PointCloud& cloud, const SE3& T);
PointCloud transformed(const PointCloud& cloud, const SE3& T);
// Drops points with a non-finite coordinate; returns how many were dropped.
std::size_t remove_non_finite(PointCloud& cloud);
// First and last absolute point time of a scan (stamp + time); (stamp, stamp) without times.
std::pair<double, double> scan_time_span(const PointCloud& scan);

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};
// Bounds of the finite points; nullopt if there are none.
std::optional<Bounds> bounds(const PointCloud& cloud);

}  // namespace sylva
