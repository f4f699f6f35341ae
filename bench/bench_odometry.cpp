// The odometry alone on a sylva sequence, with the simulator's truth (issues 24, 26; docs/RESULTS.md
// "Odometry"): ATE / RPE as `sylva odometry` reports them, per-frame error against the truth, time
// spent in register_frame only (reading excluded), an injected IMU gap, config overrides.
//
//   sylva_bench_odometry SEQ [--no-imu] [--frames N] [--config odometry.yaml] [--set key=value]...
//                        [--imu-gap T0 SECONDS] [--oracle-deskew] [--tum OUT.tum] [--verbose]
//
// --imu-gap drops the IMU samples in [t0, t0 + seconds] (t0 after the first scan), as a stopped IMU
// driver would. --oracle-deskew hands the odometry scans deskewed with the true motion (every point
// at the scan end): the bound on what a better deskew can give. --verbose prints one line per
// frame. The last line is a summary.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/trajectory_metrics.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/odometry.hpp"

using namespace sylva;

namespace {

struct Args {
  std::string seq, config, tum;
  std::vector<std::string> sets;
  bool use_imu = true, verbose = false, oracle_deskew = false;
  int frames = 0;
  double gap_t0 = -1.0, gap_s = 0.0;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw Error("missing value after " + s);
      return argv[++i];
    };
    if (s == "--no-imu") a.use_imu = false;
    else if (s == "--verbose") a.verbose = true;
    else if (s == "--oracle-deskew") a.oracle_deskew = true;
    else if (s == "--frames") a.frames = std::stoi(next());
    else if (s == "--config") a.config = next();
    else if (s == "--tum") a.tum = next();
    else if (s == "--set") a.sets.push_back(next());
    else if (s == "--imu-gap") a.gap_t0 = std::stod(next()), a.gap_s = std::stod(next());
    else if (a.seq.empty()) a.seq = s;
    else throw Error("unexpected argument " + s);
  }
  if (a.seq.empty()) throw Error("usage: sylva_bench_odometry SEQ [--no-imu] [--frames N] [--config F] [--set k=v] [--imu-gap T0 S] [--verbose]");
  return a;
}

odometry::OdometryConfig make_config(const Args& a) {
  odometry::OdometryConfig c;
  if (!a.config.empty()) apply_config(parse_yaml_file(a.config), c, a.config);
  for (const std::string& kv : a.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set wants key=value", kv);
    apply_config(parse_yaml(kv.substr(0, eq) + ": " + kv.substr(eq + 1) + "\n", "--set"), c, "--set");
  }
  c.use_imu = a.use_imu;
  return c;
}

// The scan with every point moved to the scan end by the true base motion (gt/poses_imu.tum).
PointCloud oracle_deskewed(PointCloud scan, const io::Trajectory& base, const SE3& T_base_lidar) {
  const auto [t0, t1] = scan_time_span(scan);
  const SE3 end_inv = (io::pose_at(base, t1) * T_base_lidar).inverse();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    scan.xyz[i] = end_inv * (io::pose_at(base, scan.stamp + double(scan.time[i])) * T_base_lidar * scan.xyz[i]);
    scan.time[i] = float(t1 - scan.stamp);
  }
  return scan;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) try {
  const Args a = parse(argc, argv);
  const io::SequenceMeta meta = io::read_sequence_meta(a.seq);
  const io::Trajectory truth = io::read_tum(a.seq + "/gt/poses_scan_end.tum");
  const io::Trajectory base_truth = a.oracle_deskew ? io::read_tum(a.seq + "/gt/poses_imu.tum") : io::Trajectory{};
  std::vector<ImuSample> imu = io::read_imu_csv(a.seq + "/imu.csv");
  odometry::LidarInertialOdometry lio(make_config(a), io::from_pose_array(meta.lidar.T_base_lidar),
                                      io::from_pose_array(meta.imu.T_base_imu));
  const int frames = a.frames > 0 ? std::min(a.frames, meta.frames) : meta.frames;
  io::Trajectory est;
  std::vector<double> ms;
  std::size_t next = 0, gaps = 0, degenerate = 0;
  double t_first = 0.0, iterations = 0.0;
  for (int k = 0; k < frames; ++k) {
    PointCloud scan = io::read_sequence_scan(a.seq, k).cloud;
    if (a.oracle_deskew && scan.has_time()) scan = oracle_deskewed(std::move(scan), base_truth, io::from_pose_array(meta.lidar.T_base_lidar));
    const auto [t0, t1] = scan_time_span(scan);
    if (k == 0) t_first = t0;
    std::vector<ImuSample> batch;
    for (; next < imu.size() && imu[next].t <= t1; ++next) {
      const double t = imu[next].t - t_first;
      if (!(a.gap_t0 >= 0.0 && t >= a.gap_t0 && t <= a.gap_t0 + a.gap_s)) batch.push_back(imu[next]);
    }
    const auto c0 = std::chrono::steady_clock::now();
    const odometry::FrameResult r = lio.register_frame(scan, batch);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count());
    est.stamps.push_back(r.time), est.poses.push_back(r.pose);
    gaps += r.imu_gap, iterations += r.iterations, degenerate += r.degeneracy.degenerate;
    if (!a.verbose || k == 0) continue;
    const SE3 gt0 = io::pose_at(truth, est.stamps[k - 1]), gt1 = io::pose_at(truth, r.time);
    const SE3 e = (gt0.inverse() * gt1).inverse() * (est.poses[k - 1].inverse() * r.pose);  // relative-motion error
    const Eigen::Vector3d et = e.translation() * 100.0, er = e.so3().log() * 180.0 / M_PI;
    const SE3 align = io::pose_at(truth, est.stamps[0]) * est.poses[0].inverse();
    const Eigen::Vector3d abs_cm = ((align * r.pose).translation() - gt1.translation()) * 100.0;
    std::printf("%4d it %3d corr %5zu sigma %.3f imu %d gap %d | rel err %.4f m %.3f deg (cm %+.1f %+.1f %+.1f deg %+.3f %+.3f %+.3f)"
                " abs cm %+.1f %+.1f %+.1f | %.1f ms\n", k, r.iterations, r.correspondences, r.threshold, int(r.imu_used), int(r.imu_gap),
                e.translation().norm(), e.so3().log().norm() * 180.0 / M_PI, et.x(), et.y(), et.z(), er.x(), er.y(), er.z(),
                abs_cm.x(), abs_cm.y(), abs_cm.z(), ms.back());
  }
  const nlohmann::json block = eval::odometry_block(truth, est);
  double mean = 0.0;
  for (double m : ms) mean += m / double(ms.size());
  // Drift: the last position's error with the first pose aligned to the truth (issue 24's corridor).
  const SE3 align = io::pose_at(truth, est.stamps[0]) * est.poses[0].inverse();
  const double drift = ((align * est.poses.back()).translation() - io::pose_at(truth, est.stamps.back()).translation()).norm();
  std::printf("summary: %d frames, ATE %.4f m, RPE %.3f %%, %.2f ms/frame (p95 %.2f), %.1f iterations, %zu IMU-gap frames,"
              " %zu degenerate, drift %.3f m\n",
              frames, block["ate_rmse_m"].get<double>(), block["rpe_percent"].get<double>(), mean, percentile(ms, 0.95),
              iterations / double(frames), gaps, degenerate, drift);
  if (!a.tum.empty()) io::write_tum(a.tum, est);
  std::printf("RPE by length:");
  for (const auto& [len, v] : block["rpe_percent_by_length"].items()) std::printf(" %s m %.2f %%", len.c_str(), v.get<double>());
  std::printf("\n");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "sylva_bench_odometry: %s\n", e.what());
  return 1;
}
