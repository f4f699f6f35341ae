#pragma once
// Format detection and one entry point to read/write any point-cloud file io knows.
#include <string>

#include "sylva/io/cloud_file.hpp"

namespace sylva::io {

enum class FileKind {
  KittiBin,          // .bin scan
  SemanticKittiLabel,
  Ply,
  Pcd,
  Las,
  KittiCalib,        // calib.txt
  KittiPoses,        // 12 numbers a line
  KittiTimes,        // one number a line
  TumTrajectory,     // 8 numbers a line
  KittiSequence,     // directory with velodyne/
  SylvaSequence,     // directory with sequence.yaml (docs/formats.md)
  Mcap,              // .mcap (ROS 2 bag or any MCAP), read by sylva_ros
  Rosbag2,           // directory with metadata.yaml, or a lone .db3
  Pcap,              // packet capture (Ouster lidar + IMU packets)
  Unknown
};

const char* to_string(FileKind k);
// By magic bytes first (PLY, LAS, PCD), then extension, then (for .txt) by content.
// Throws sylva::Error for a missing path.
FileKind detect_kind(const std::string& path);

// Reads a PLY, PCD, LAS or KITTI .bin; other kinds are an error naming the kind.
CloudFile read_cloud(const std::string& path);
// Writes by extension: .ply (binary), .pcd (binary), .bin (KITTI). Atomic.
void write_cloud(const std::string& path, const PointCloud& cloud);

}  // namespace sylva::io
