#include "sylva/pipeline/odometry_stage.hpp"

#include <chrono>
#include <limits>

#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/deskew.hpp"

namespace sylva::pipeline {
namespace {
using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t) { return std::chrono::duration<double, std::milli>(clock_type::now() - t).count(); }
}  // namespace

std::unique_ptr<OdometryStage> OdometryStage::lio(const odometry::OdometryConfig& config, const SourceInfo& source,
                                                  Options o) {
  std::unique_ptr<OdometryStage> s(new OdometryStage(o));
  s->T_base_lidar_ = source.T_base_lidar;
  s->use_imu_ = config.use_imu;
  s->lio_.emplace(config, source.T_base_lidar, source.T_base_imu);
  return s;
}

std::unique_ptr<OdometryStage> OdometryStage::trajectory(io::Trajectory poses, const SourceInfo& source, Options o) {
  std::unique_ptr<OdometryStage> s(new OdometryStage(o));
  s->T_base_lidar_ = source.T_base_lidar;
  s->trajectory_ = std::move(poses);
  return s;
}

std::unique_ptr<OdometryStage> OdometryStage::none(Options o) { return std::unique_ptr<OdometryStage>(new OdometryStage(o)); }

void OdometryStage::process(Frame& f) {
  const auto t0 = clock_type::now();
  std::tie(f.t_start, f.t_end) = scan_time_span(f.scan);
  if (lio_) {
    const odometry::FrameResult r = lio_->register_frame(f.scan, use_imu_ ? f.imu : std::vector<ImuSample>{});
    f.T_start = r.start_pose, f.T_end = r.pose;
    f.t_start = r.start_time, f.t_end = r.time;
    f.odometry = OdometryDiagnostics{r.keypoints.size(), r.correspondences, r.iterations, r.threshold,
                                     r.beta,             r.imu_used,        r.gravity_term, r.imu_gap,
                                     r.degeneracy};
    f.posed = true;
  } else if (trajectory_) {
    f.T_start = io::pose_at(*trajectory_, f.t_start);
    f.T_end = io::pose_at(*trajectory_, f.t_end);
    f.posed = true;
  }
  f.ms[std::size_t(StageId::Odometry)] = ms_since(t0);
  if (!options_.make_cloud) return;
  const auto t1 = clock_type::now();
  make_cloud(f);
  f.ms[std::size_t(StageId::Redeskew)] = ms_since(t1);
}

// D4.4 §3: the scan re-deskewed with the optimised start and end poses by se(3) interpolation, to
// the sensor frame at the scan end; points closer than min_range to the sensor dropped.
void OdometryStage::make_cloud(Frame& f) const {
  if (!f.posed) {
    f.cloud_index.clear();
    if (options_.keep_scan) f.cloud = f.scan;
    else f.cloud = std::move(f.scan), f.scan = PointCloud{};
    return;
  }
  const PointCloud d = odometry::redeskew(transformed(f.scan, T_base_lidar_), f.T_start, f.t_start, f.T_end, f.t_end,
                                          options_.min_range, std::numeric_limits<double>::infinity(),
                                          T_base_lidar_.translation(), &f.cloud_index);
  f.cloud = transformed(d, T_base_lidar_.inverse());
}

}  // namespace sylva::pipeline
