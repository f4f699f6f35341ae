#pragma once
// sensor_msgs/PointCloud2 <-> sylva::PointCloud. Reading takes any field layout,
// datatype and byte order; writing produces float32 fields a viewer understands.
#include <string>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/ros/messages.hpp"

namespace sylva::ros {

// Fields read: x y z (required), intensity (or reflectivity / signal), ring, label, and the
// per-point time in the forms drivers publish (docs/formats.md):
//   `t`          uint32 ns after the header stamp (Ouster)
//   `time`       float32 s after the header stamp (Velodyne)
//   `timestamp`  float64 absolute s (Hesai) or absolute ns (Livox, values > 1e12)
//   `offset_time` uint32 ns after the header stamp (Livox custom)
// Other fields become extras. Points with a non-finite coordinate (is_dense false) are
// dropped. The cloud's stamp is the header stamp, or the earliest absolute point time.
PointCloud to_point_cloud(const PointCloud2& msg, const std::string& context);

enum class TimeField { OusterNs, FloatSeconds };

struct PointCloud2Options {
  TimeField time = TimeField::OusterNs;
  std::vector<std::string> extras;  // cloud extras to write as float32 fields (e.g. traversability)
};

// x y z (float32, float64 past 1e5 m), intensity, time, ring, label, extras; the header's
// stamp is the cloud's stamp.
PointCloud2 to_point_cloud2(const PointCloud& cloud, const std::string& frame_id,
                            const PointCloud2Options& options = {});

}  // namespace sylva::ros
