#include "sylva/pipeline/frame_source.hpp"

#include <sstream>

#include "sources.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"

namespace sylva::pipeline {

std::vector<CameraImage> FrameSource::read_images(std::size_t) const { return {}; }

std::unique_ptr<FrameSource> open_source(const std::string& path, const SourceOptions& o) {
  const io::FileKind kind = io::detect_kind(path);
  const bool bag = kind == io::FileKind::Mcap || kind == io::FileKind::Rosbag2;
  const bool scan_file = kind == io::FileKind::Ply || kind == io::FileKind::Pcd || kind == io::FileKind::Las ||
                         kind == io::FileKind::KittiBin;
  if (!bag && (!o.lidar_topic.empty() || !o.imu_topic.empty()))
    throw Error("--lidar-topic and --imu-topic apply to ROS 2 bags only", path);
  if (kind != io::FileKind::Pcap && !o.ouster_metadata.empty())
    throw Error("--meta applies to Ouster pcap files only", path);
  if (!scan_file && !o.camera.image.empty())
    throw Error("--image applies to a single scan file; a sequence brings its own camera", path);
  std::unique_ptr<FrameSource> s;
  if (kind == io::FileKind::SylvaSequence) s = open_sequence_source(path);
  else if (kind == io::FileKind::KittiSequence) s = open_kitti_source(path);
  else if (bag) s = open_bag_source(path, o);
  else if (kind == io::FileKind::Pcap) s = open_ouster_source(path, o);
  else if (scan_file) s = open_scan_file_source(path, o);
  else
    throw Error(std::string("not an input sylva reads (a sylva or KITTI sequence, a ROS 2 bag, an Ouster pcap or a "
                            "scan file) but a ") + io::to_string(kind), path);
  if (s->info().frames == 0) throw Error("the recording holds no scans", path);
  return s;
}

SE3 parse_pose(const std::string& text) {
  std::istringstream in(text);
  double v[7];
  for (double& x : v)
    if (!(in >> x)) throw Error("a pose is 'x y z qx qy qz qw' (metres, TUM order)", text);
  std::string rest;
  if (in >> rest) throw Error("a pose is 'x y z qx qy qz qw' (metres, TUM order): extra text", text);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > 1e-3) throw Error("the pose's quaternion is not of unit length", text);
  return SE3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

}  // namespace sylva::pipeline
