#pragma once
// Where frames come from (ARCHITECTURE.md "INPUT"): a sylva sequence, a KITTI / SemanticKITTI
// sequence directory, a ROS 2 bag (MCAP or rosbag2 sqlite), an Ouster pcap with its metadata, or a
// single scan file (PLY, PCD, LAS, KITTI .bin) as a one-frame source. Every command reads its input
// through open_source(); a source knows its sensors' extrinsics and, for simulated data, the truth.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sylva/core/imu_sample.hpp"
#include "sylva/core/lie.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/pipeline/frame.hpp"

namespace sylva::pipeline {

struct CameraInfo {
  std::string name;
  fusion::CameraModel model;
  SE3 T_camera_lidar;  // p_camera = T_camera_lidar * p_lidar (Overcoming Nature §IV-A)
};

// What the simulator (or a labelled dataset) knows beyond the sensors.
struct SourceTruth {
  std::optional<io::Trajectory> base_trajectory;  // base poses at the IMU rate (sylva gt/poses_imu.tum)
  std::string scan_end_poses;                     // TUM file of base poses at scan ends (trajectory metrics)
  std::string grid_truth_dir;                     // gt/ with elevation.npy, traversable.npy, footprint.csv
  std::optional<io::SequenceMeta> sequence;       // the simulated sequence's metadata (raster, footprint)
};

struct SourceInfo {
  std::string path;
  std::string kind;             // "sylva sequence", "KITTI sequence", "ROS 2 bag", "Ouster pcap", "scan file"
  std::size_t frames = 0;
  double period = 0.1;          // s between scans
  SE3 T_base_lidar, T_base_imu;
  double lidar_min_range = 0.0;  // m, the sensor's own (closer points are not returns)
  double robot_height = 0.0;     // m above the ground; 0: unknown (grid.robot_height must say)
  std::vector<CameraInfo> cameras;
  SourceTruth truth;
  std::vector<std::string> notes, warnings;  // what the reader assumed or repaired (the CLI prints them)
};

// Options a command passes through to the readers.
struct SourceOptions {
  std::string lidar_topic, imu_topic;  // bags: default the only topic of each type
  std::string ouster_metadata;         // Ouster: default the .json beside the pcap
  std::string ouster_sensor;           // Ouster: port, serial or address (ros::read_ouster_pcap)
  std::optional<SE3> T_base_lidar;     // overrides the source's extrinsic (--T-base-lidar)
  // A single scan file with one camera image (sylva fuse): the images the segmentation back end
  // reads and the calibration.
  struct Camera {
    std::string image, labels, confidence;  // labels: class ids; sylva ids when labels_are_sylva
    bool labels_are_sylva = false;
    std::string intrinsics, extrinsic, distortion;
    bool invert_extrinsic = false;           // the file holds T_lidar_camera
  } camera;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  const SourceInfo& info() const { return info_; }
  // Every IMU sample of the recording in time order, IMU frame (read up front: small).
  const std::vector<ImuSample>& imu() const { return imu_; }
  // Scan k (sensor frame, `stamp` set, `time` relative to it). Throws sylva::Error for a scan that
  // cannot be read; the runner then warns and skips it.
  virtual PointCloud read_scan(std::size_t k) const = 0;
  // The camera images of scan k; throws sylva::Error when one cannot be read.
  virtual std::vector<CameraImage> read_images(std::size_t k) const;

 protected:
  SourceInfo info_;
  // Mutable for a live source (sylva navigate's simulator), which appends the samples of scan k in
  // read_scan(k): the runner's reader thread reads imu() only after read_scan, on the same thread.
  mutable std::vector<ImuSample> imu_;
};

// The source for any INPUT kind; throws sylva::Error naming the path for anything else, for a
// recording without scans, and for options that do not apply to the kind.
std::unique_ptr<FrameSource> open_source(const std::string& path, const SourceOptions& options = {});

// "x y z qx qy qz qw" (TUM order, metres) or a YAML/text file holding it, as --T-base-lidar takes it.
SE3 parse_pose(const std::string& text);

}  // namespace sylva::pipeline
