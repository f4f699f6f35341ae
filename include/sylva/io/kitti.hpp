#pragma once
// KITTI odometry files: Velodyne scans (.bin, float32 x y z reflectance per point),
// SemanticKITTI labels (.label, uint32 per point: low 16 bits class, high 16 instance)
// and calib.txt (named 3x4 matrices, e.g. P0..P3 and Tr = velodyne -> camera 0).
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/lie.hpp"
#include "sylva/io/cloud_file.hpp"

namespace sylva::io {

CloudFile read_kitti_bin(const std::string& path);
CloudFile read_kitti_bin_memory(std::string_view data, const std::string& source);
// float32 x y z intensity (intensity 0 where the cloud has none).
void write_kitti_bin(const std::string& path, const PointCloud& cloud);

struct SemanticLabels {
  std::vector<std::uint16_t> label;     // SemanticKITTI class id (low 16 bits)
  std::vector<std::uint16_t> instance;  // instance id (high 16 bits)
};
// `expected_points` (if non-zero) must match the file's count: a label file of
// another scan is an error, not a silently shifted labelling.
SemanticLabels read_semantic_kitti_labels(const std::string& path, std::size_t expected_points = 0);
SemanticLabels read_semantic_kitti_labels_memory(std::string_view data, const std::string& source,
                                                 std::size_t expected_points = 0);
// Reads `bin` and, when `label_path` is non-empty, its labels into cloud.label
// (+ extras["instance"]).
CloudFile read_semantic_kitti(const std::string& bin_path, const std::string& label_path);

struct KittiCalib {
  std::map<std::string, Eigen::Matrix<double, 3, 4>> matrices;  // in file order by name
  // Tr (velodyne -> camera 0) when present.
  bool has_tr() const { return matrices.count("Tr") != 0; }
  SE3 tr() const;
};
KittiCalib read_kitti_calib(const std::string& path);
KittiCalib parse_kitti_calib(std::string_view text, const std::string& source);

}  // namespace sylva::io
