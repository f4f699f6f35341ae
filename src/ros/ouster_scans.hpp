#pragma once
// Lidar packets of one sensor -> scans (internal to sylva_ros).
#include <cstdint>
#include <deque>
#include <string_view>
#include <vector>

#include "ouster_packets.hpp"

namespace sylva::ros::ouster {

// Range -> sensor-frame point (user manual, "Lidar Range Data To Sensor XYZ Coordinate Frame"):
// the beam leaves its origin, offset from the lidar origin by beam_to_lidar_transform, at the
// encoder angle of its column plus the beam's azimuth and altitude; lidar_to_sensor follows.
class BeamGeometry {
 public:
  explicit BeamGeometry(const OusterMetadata& m);
  Eigen::Vector3d point(int beam, int measurement_id, double range_mm) const;

 private:
  std::vector<double> cos_alt_, sin_alt_, cos_azi_, sin_azi_, cos_enc_, sin_enc_;
  double offset_x_mm_, offset_z_mm_, offset_mm_;  // offset_mm_: |beam origin - lidar origin|
  Eigen::Matrix3d R_;
  Eigen::Vector3d t_mm_;
};

// One scan per frame id (and initialization id: a restarted sensor counts frames anew). Columns
// are placed by measurement id, so packets reordered across a frame boundary and a column
// received twice (counted) do no harm; a capture's first and last frames may be partial.
class ScanAssembler {
 public:
  ScanAssembler(const OusterMetadata& m, const PacketLayout& L) : m_(m), L_(L), geometry_(m), profile_(profile_info(m.profile)) {}
  void add(std::string_view packet, const PacketHeader& h);
  std::vector<OusterScan> finish();
  std::size_t duplicate_columns() const { return duplicates_; }

 private:
  struct Open {
    OusterScan scan;
    std::uint32_t init_id = 0;
    std::uint64_t t0 = UINT64_MAX;  // earliest column stamp
    std::vector<std::uint64_t> ns;  // per point, made relative when the scan closes
    std::vector<bool> seen;         // by measurement id
    PointCloud second;              // second returns, appended when the scan closes
    std::vector<std::uint64_t> second_ns;
  };
  Open& scan_for(const PacketHeader& h);
  void add_column(Open& o, const char* column, const ColumnHeader& c);
  void add_point(PointCloud& cloud, std::vector<std::uint64_t>& ns, int beam, const ColumnHeader& c, const char* px,
                 Bits range, Bits reflectivity) const;
  void close(Open& o);

  const OusterMetadata& m_;
  PacketLayout L_;
  BeamGeometry geometry_;
  const ProfileInfo& profile_;
  std::deque<Open> open_;  // at most two: this frame and the one before
  std::vector<OusterScan> done_;
  std::size_t duplicates_ = 0;
};

}  // namespace sylva::ros::ouster
