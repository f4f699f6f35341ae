#pragma once
// The sylva sequence directory (docs/formats.md): what `sylva simulate` writes and
// every stage can read. Poses in files are x y z qx qy qz qw (TUM order).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/io/cloud_file.hpp"
#include "sylva/io/trajectory.hpp"

namespace sylva::io {

using PoseArray = std::array<double, 7>;  // x y z qx qy qz qw
PoseArray to_pose_array(const SE3& T);
SE3 from_pose_array(const PoseArray& p);

struct LidarMeta {
  std::string model;
  double rate_hz = 10.0;
  int rings = 0, columns = 0;
  double min_range = 0.0, max_range = 0.0;
  PoseArray T_base_lidar = {0, 0, 0, 0, 0, 0, 1};
  template <class V>
  void visit(V& v) {
    v("model", model); v("rate_hz", rate_hz); v("rings", rings); v("columns", columns);
    v("min_range", min_range); v("max_range", max_range); v("T_base_lidar", T_base_lidar);
  }
};

struct ImuMeta {
  double rate_hz = 0.0;
  double gyro_noise_density = 0, accel_noise_density = 0, gyro_bias_random_walk = 0, accel_bias_random_walk = 0;
  PoseArray T_base_imu = {0, 0, 0, 0, 0, 0, 1};
  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz); v("gyro_noise_density", gyro_noise_density);
    v("accel_noise_density", accel_noise_density); v("gyro_bias_random_walk", gyro_bias_random_walk);
    v("accel_bias_random_walk", accel_bias_random_walk); v("T_base_imu", T_base_imu);
  }
};

struct CameraMeta {
  bool enabled = false;
  double rate_hz = 0.0;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  PoseArray T_base_camera = {0, 0, 0, 0, 0, 0, 1};  // optical frame: z forward, x right, y down
  template <class V>
  void visit(V& v) {
    v("enabled", enabled); v("rate_hz", rate_hz); v("width", width); v("height", height);
    v("fx", fx); v("fy", fy); v("cx", cx); v("cy", cy); v("T_base_camera", T_base_camera);
  }
};

struct RasterMeta {  // ground-truth rasters gt/elevation.npy, gt/traversable.npy
  double origin_x = 0, origin_y = 0, resolution = 0.1;  // world x, y of cell (0, 0)'s corner
  int rows = 0, cols = 0;                               // row = y index, col = x index
  template <class V>
  void visit(V& v) {
    v("origin_x", origin_x); v("origin_y", origin_y); v("resolution", resolution); v("rows", rows); v("cols", cols);
  }
};

struct SequenceMeta {
  std::string format = "sylva-sequence";
  int version = 1;
  std::string generator;  // "sylva simulate 0.1.0"
  std::string preset;
  std::uint64_t seed = 0;
  int frames = 0;
  double robot_height_m = 0.0;  // platform height above the ground (grid sectors)
  double footprint_length_m = 0.0, footprint_width_m = 0.0;  // gt/footprint.csv rectangle
  LidarMeta lidar;
  ImuMeta imu;
  CameraMeta camera;
  RasterMeta raster;
  template <class V>
  void visit(V& v) {
    v("format", format); v("version", version); v("generator", generator); v("preset", preset);
    v("seed", seed); v("frames", frames); v("robot_height_m", robot_height_m);
    v("footprint_length_m", footprint_length_m); v("footprint_width_m", footprint_width_m); v("lidar", lidar);
    v("imu", imu); v("camera", camera); v("raster", raster);
  }
};

// Paths inside a sequence directory.
std::string sequence_scan_path(const std::string& dir, int index);          // scans/000042.ply
std::string sequence_image_path(const std::string& dir, int index, bool label);  // camera/000042.png, _label.png

bool is_sequence_dir(const std::string& dir);
void write_sequence_meta(const std::string& dir, const SequenceMeta& meta);
SequenceMeta read_sequence_meta(const std::string& dir);

// Scans are binary PLY: float x y z intensity, uint t (ns since the scan start),
// ushort ring, ushort label; "comment sylva_stamp <scan start>" carries the start time.
void write_sequence_scan(const std::string& dir, int index, const PointCloud& cloud);
CloudFile read_sequence_scan(const std::string& dir, int index);

// imu.csv: header "t,ax,ay,az,gx,gy,gz", one sample a line, IMU frame, SI units.
void write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples);
// Timestamps must increase; with `reordered` given, samples out of order are sorted back (repeated
// stamps dropped) and counted there instead of being an error (issue 12: keep driving).
std::vector<ImuSample> read_imu_csv(const std::string& path, std::size_t* reordered = nullptr);

}  // namespace sylva::io
