#pragma once
// The bound objects that own library data which NumPy views point into (their arrays' base).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/pipeline/frame_source.hpp"

namespace sylva::python {

// sylva.Cloud: a PointCloud (io::read_cloud, a source's raw scan, or built from arrays).
struct Cloud {
  PointCloud cloud;
  std::string format;  // what the reader said ("PLY binary_little_endian"), empty otherwise
};

// sylva.Source: what open_source() returns, shared by its frames (lazy images).
struct Source {
  std::shared_ptr<pipeline::FrameSource> source;
  std::string path;
};

// sylva.Frame: one scan as the runner hands it to the stages (gated, finite points only), the IMU
// samples since the previous frame, the images (read on first access) and the truth pose.
struct Frame {
  std::shared_ptr<pipeline::FrameSource> source;
  std::size_t index = 0;
  PointCloud scan;
  std::vector<std::uint32_t> scan_index;  // index in the file per point; empty: identity
  std::size_t points_in_file = 0;
  std::vector<ImuSample> imu;
  double t_start = 0.0, t_end = 0.0;
  std::optional<SE3> truth_start, truth_end;  // the simulator's base poses at t_start / t_end
  std::optional<std::vector<pipeline::CameraImage>> images;
};

// sylva.Registration: one Odometry.register() result, its poses kept exact for deskew().
struct Registration {
  odometry::FrameResult r;
};

// A Frame or a Cloud argument (points with times and stamp): the cloud it holds.
const PointCloud* cloud_of(py::handle obj);

}  // namespace sylva::python
