#include "sylva/sim/sequence.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/obstacles.hpp"
#include "sylva/sim/random.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {
namespace fs = std::filesystem;

namespace {

SE3 pose(double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  return SE3(SO3::from_rpy(roll, pitch, yaw), Eigen::Vector3d(x, y, z));
}

// Camera optical frame (z forward, x right, y down) looking along base +x, pitched down.
SE3 forward_camera(double x, double y, double z, double pitch_down) {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: optical x,y,z in base coordinates
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(pitch_down, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return SE3(SO3::from_matrix(tilt * R), Eigen::Vector3d(x, y, z));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Non-traversable cells: rigid things within robot height (stems, low branches, rocks,
// logs, shrubs). Grass and branches above the robot are traversable (Overcoming Nature §IV-F).
std::vector<std::uint8_t> traversable_mask(const World& w, const io::RasterMeta& r, double robot_height) {
  std::vector<std::uint8_t> mask(std::size_t(r.rows) * r.cols, 1);
  auto stamp_disc = [&](double cx, double cy, double radius) {
    const int c0 = int(std::floor((cx - radius - r.origin_x) / r.resolution));
    const int c1 = int(std::floor((cx + radius - r.origin_x) / r.resolution));
    const int r0 = int(std::floor((cy - radius - r.origin_y) / r.resolution));
    const int r1 = int(std::floor((cy + radius - r.origin_y) / r.resolution));
    for (int row = std::max(r0, 0); row <= std::min(r1, r.rows - 1); ++row)
      for (int col = std::max(c0, 0); col <= std::min(c1, r.cols - 1); ++col) {
        const double x = r.origin_x + (col + 0.5) * r.resolution, y = r.origin_y + (row + 0.5) * r.resolution;
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius + 0.25 * r.resolution * r.resolution)
          mask[std::size_t(row) * r.cols + col] = 0;
      }
  };
  for (const ObstacleDisc& d : low_obstacles(w, robot_height, true)) stamp_disc(d.center.x(), d.center.y(), d.radius);
  return mask;
}

void write_tum_lines(const std::string& path, const std::vector<double>& t, const std::vector<SE3>& poses) {
  io::Trajectory traj;
  traj.stamps = t;
  traj.poses = poses;
  io::write_tum(path, traj);
}


// A fresh sibling directory `.NAME.partial` next to out, with the sequence's subdirectories.
fs::path make_partial_dir(const fs::path& out, bool camera) {
  std::string name = ".";  // appended, not "." + name: GCC 12 warns falsely (-Wrestrict) on that once inlined
  name += out.filename().string();
  name += ".partial";
  const fs::path tmp = out.parent_path() / name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "scans", ec);
  fs::create_directories(tmp / "gt", ec);
  if (camera) fs::create_directories(tmp / "camera", ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), tmp.string());
  return tmp;
}

// IMU over the whole sequence, one sample past the last scan end, with the true base pose
// at each sample; returns the number of samples.
std::size_t write_imu(const fs::path& tmp, const PlatformTrajectory& traj, const Preset& p, double duration,
                      std::uint64_t seed) {
  const std::vector<ImuSample> imu =
      simulate_imu(traj, p.T_base_imu, p.imu_rate_hz, p.imu_noise, stream_seed(seed, 1), 0.0, duration + 1.5 / p.imu_rate_hz);
  io::write_imu_csv((tmp / "imu.csv").string(), imu);
  std::vector<double> t;
  std::vector<SE3> poses;
  for (const auto& s : imu) t.push_back(s.t), poses.push_back(traj.at(s.t).pose);
  write_tum_lines((tmp / "gt" / "poses_imu.tum").string(), t, poses);
  return imu.size();
}

// Footprint trace: the base projected onto the bare earth, at 20 Hz.
void write_footprint(const fs::path& tmp, const PlatformTrajectory& traj, const World& world, double duration) {
  std::string fp = "t,x,y,z,yaw\n";
  char buf[160];
  for (double tt = 0.0; tt <= duration + 1e-9; tt += 0.05) {
    const SE3 T = traj.at(tt).pose;
    const Eigen::Vector3d x = T.translation();
    const Eigen::Vector3d fwd = T.rotation().col(0);
    const int n = std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.6f,%.6f\n", tt, x.x(), x.y(),
                                world.terrain.height(x.x(), x.y()), std::atan2(fwd.y(), fwd.x()));
    fp.append(buf, std::size_t(n));
  }
  write_file_atomic((tmp / "gt" / "footprint.csv").string(), fp);
}

// One LiDAR scan per frame (and one camera image at each scan's middle, where dynamic
// objects were placed), with the scan-end ground truth.
void write_frames(const fs::path& tmp, Scene& scene, const LidarModel& lidar, const PlatformTrajectory& traj,
                  const Preset& p, const SimulateOptions& opt, SimulateSummary& sum,
                  const std::function<void(int, int)>& progress) {
  SelfBody body{p.self_returns ? p.body : std::vector<BodyBox>{}, p.T_base_lidar};
  const std::string dir = tmp.string();
  const double period = 1.0 / lidar.rate_hz;
  std::vector<double> scan_end_t;
  std::vector<SE3> scan_end_pose;
  std::string scans_csv = "index,start_s,end_s,points\n";
  std::string camera_csv = "index,t\n";
  const auto sensor_pose = [&](double t) { return traj.at(t).pose * p.T_base_lidar; };
  for (int k = 0; k < opt.frames; ++k) {
    const double ts = k * period;
    scene.set_time(ts + 0.5 * period);
    auto t0 = std::chrono::steady_clock::now();
    const PointCloud cloud = simulate_scan(scene, lidar, sensor_pose, ts, stream_seed(opt.seed, 1000 + k), &body);
    sum.lidar_s += seconds_since(t0);
    io::write_sequence_scan(dir, k, cloud);
    sum.points += cloud.size();
    char buf[128];
    std::snprintf(buf, sizeof buf, "%d,%.9f,%.9f,%zu\n", k, ts, ts + period, cloud.size());
    scans_csv += buf;
    scan_end_t.push_back(ts + period);
    scan_end_pose.push_back(traj.at(ts + period).pose);
    if (opt.camera) {
      const double tc = ts + 0.5 * period;
      t0 = std::chrono::steady_clock::now();
      const CameraImage img = render_camera(scene, p.camera, traj.at(tc).pose * p.T_base_camera);
      sum.camera_s += seconds_since(t0);
      io::write_png(io::sequence_image_path(dir, k, false), {img.width, img.height, 3, img.rgb});
      io::write_png(io::sequence_image_path(dir, k, true), {img.width, img.height, 1, img.label});
      std::snprintf(buf, sizeof buf, "%d,%.9f\n", k, tc);
      camera_csv += buf;
      ++sum.images;
    }
    if (progress) progress(k + 1, opt.frames);
  }
  write_file_atomic((tmp / "scans.csv").string(), scans_csv);
  if (opt.camera) write_file_atomic((tmp / "camera" / "times.csv").string(), camera_csv);
  write_tum_lines((tmp / "gt" / "poses_scan_end.tum").string(), scan_end_t, scan_end_pose);
}

// Ground-truth rasters around the driven path (+-20 m) at 0.1 m: bare-earth elevation and
// the traversable mask. Adds the path length to sum.
io::RasterMeta write_truth_rasters(const fs::path& tmp, const World& world, const PlatformTrajectory& traj,
                                   const Preset& p, double duration, SimulateSummary& sum) {
  io::RasterMeta r;
  r.resolution = 0.1;
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (double tt = 0.0; tt <= duration + 1e-9; tt += 0.1) {
    const Eigen::Vector2d xy = traj.at(tt).pose.translation().head<2>();
    lo = lo.cwiseMin(xy), hi = hi.cwiseMax(xy);
    if (tt > 0.0) sum.path_length_m += (xy - traj.at(tt - 0.1).pose.translation().head<2>()).norm();
  }
  r.origin_x = std::floor(lo.x() - 20.0), r.origin_y = std::floor(lo.y() - 20.0);
  r.cols = int(std::ceil((hi.x() + 20.0 - r.origin_x) / r.resolution));
  r.rows = int(std::ceil((hi.y() + 20.0 - r.origin_y) / r.resolution));
  std::vector<float> elevation(std::size_t(r.rows) * r.cols);
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col)
      elevation[std::size_t(row) * r.cols + col] = float(world.terrain.height(
          r.origin_x + (col + 0.5) * r.resolution, r.origin_y + (row + 0.5) * r.resolution));
  io::write_npy((tmp / "gt" / "elevation.npy").string(), elevation, r.rows, r.cols);
  io::write_npy((tmp / "gt" / "traversable.npy").string(), traversable_mask(world, r, p.robot_height_m), r.rows,
                r.cols);
  return r;
}

io::SequenceMeta sequence_meta(const Preset& p, const SimulateOptions& opt, const LidarModel& lidar,
                               const io::RasterMeta& raster) {
  io::SequenceMeta meta;
  meta.generator = "sylva simulate " SYLVA_VERSION;
  meta.preset = p.name;
  meta.seed = opt.seed;
  meta.frames = opt.frames;
  meta.robot_height_m = p.robot_height_m;
  meta.footprint_length_m = p.footprint_length_m;
  meta.footprint_width_m = p.footprint_width_m;
  meta.lidar.model = lidar.name;
  meta.lidar.rate_hz = lidar.rate_hz;
  meta.lidar.rings = int(lidar.elevation_deg.size());
  meta.lidar.columns = lidar.non_repetitive ? 0 : lidar.columns;
  meta.lidar.min_range = lidar.min_range;
  meta.lidar.max_range = lidar.max_range;
  meta.lidar.T_base_lidar = io::to_pose_array(p.T_base_lidar);
  meta.imu.rate_hz = p.imu_rate_hz;
  meta.imu.gyro_noise_density = p.imu_noise.gyro_noise_density;
  meta.imu.accel_noise_density = p.imu_noise.accel_noise_density;
  meta.imu.gyro_bias_random_walk = p.imu_noise.gyro_bias_random_walk;
  meta.imu.accel_bias_random_walk = p.imu_noise.accel_bias_random_walk;
  meta.imu.T_base_imu = io::to_pose_array(p.T_base_imu);
  meta.camera.enabled = opt.camera;
  if (opt.camera) {
    meta.camera.rate_hz = lidar.rate_hz;
    meta.camera.width = p.camera.width, meta.camera.height = p.camera.height;
    meta.camera.fx = p.camera.fx, meta.camera.fy = p.camera.fy, meta.camera.cx = p.camera.cx,
    meta.camera.cy = p.camera.cy;
    meta.camera.T_base_camera = io::to_pose_array(p.T_base_camera);
  }
  meta.raster = raster;
  return meta;
}

}  // namespace

namespace {

BodyBox box(double x0, double x1, double y0, double y1, double z0, double z1) {
  return {Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

// Walking operator with a Hesai XT32 on a backpack (D4.4 Frontier): bobbing gait, fast yaw.
void backpack_forest(Preset& p) {
  p.platform = Platform::Backpack;
  p.world.stems_per_ha = 800;
  p.world.shrubs_per_ha = 500;
  p.world.grass_cover = 0.3;
  p.trajectory.speed_mps = 1.2;
  p.trajectory.base_height_m = 1.5;
  p.trajectory.bob_amplitude_m = 0.03;
  p.trajectory.bob_frequency_hz = 1.8;
  p.trajectory.yaw_sway_amplitude_rad = 0.08;
  p.trajectory.yaw_sway_frequency_hz = 0.9;
  p.trajectory.max_yaw_rate = 1.5;
  p.lidar = "xt32";
  p.imu_rate_hz = 400.0;
  p.T_base_lidar = pose(0.0, 0.0, 0.35, 0.0, 0.0, 0.0);
  p.T_base_imu = pose(-0.05, 0.02, 0.25, 0.0, 0.0, 0.0);
  p.T_base_camera = forward_camera(0.1, 0.0, 0.2, 0.25);
  p.robot_height_m = 1.9;
  p.footprint_length_m = 0.5;
  p.footprint_width_m = 0.5;
  // The pack and the operator's head in front of it.
  p.body = {box(-0.3, 0.0, -0.2, 0.2, -0.5, 0.25), box(0.05, 0.3, -0.1, 0.1, 0.0, 0.25)};
}

// Wheeled robot on a trail with grass, bushes and overhanging branches (Overcoming Nature Warthog):
// Ouster OS1-64 on a mast, front camera.
void ugv_trail(Preset& p) {
  p.platform = Platform::Ugv;
  p.world.stems_per_ha = 450;
  p.world.shrubs_per_ha = 600;
  p.world.grass_cover = 0.5;
  p.world.overhanging_branches_per_100m = 12;
  p.world.walking_person = true;
  p.trajectory.speed_mps = 1.5;
  p.trajectory.base_height_m = 0.3;
  p.trajectory.max_yaw_rate = 0.6;
  p.lidar = "os1-64";
  p.imu_rate_hz = 400.0;
  p.T_base_lidar = pose(0.25, 0.0, 0.75, 0.0, 0.0, 0.0);
  p.T_base_imu = pose(0.05, -0.03, 0.15, 0.0, 0.0, 0.0);
  p.T_base_camera = forward_camera(0.55, 0.0, 0.55, 0.15);
  p.robot_height_m = 1.1;
  p.world.trail_clearance_m = p.robot_height_m + 0.1;  // the trail is cut for this robot
  p.footprint_length_m = 1.5;
  p.footprint_width_m = 1.2;
  p.body = {box(-0.7, 0.7, -0.55, 0.55, -0.15, 0.3), box(0.15, 0.35, -0.06, 0.06, 0.3, 0.62)};  // chassis, mast
}

// Slow heavy forestry machine, OS1-128 mounted high on the cabin.
void harvester(Preset& p) {
  p.platform = Platform::Harvester;
  p.world.stems_per_ha = 1000;
  p.world.trail_width_m = 4.5;
  p.trajectory.speed_mps = 0.6;
  p.trajectory.base_height_m = 0.8;
  p.trajectory.max_yaw_rate = 0.3;
  p.lidar = "os1-128";
  p.imu_rate_hz = 200.0;
  p.T_base_lidar = pose(0.5, 0.0, 3.2, 0.0, 0.0, 0.0);
  p.T_base_imu = pose(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
  p.T_base_camera = forward_camera(1.0, 0.0, 2.8, 0.3);
  p.robot_height_m = 3.5;
  p.footprint_length_m = 7.0;
  p.footprint_width_m = 2.8;
  // Frame, cabin, the crane's boom ahead.
  p.body = {box(-3.0, 3.5, -1.4, 1.4, -0.3, 0.6), box(-0.8, 1.2, -1.1, 1.1, 0.6, 3.0), box(1.5, 4.5, -0.25, 0.25, 2.2, 2.6)};
}

// Issue 20: a Warthog on a dirt trail through a meadow (tall grass, bushes, a few trees, a tree line
// 15-40 m away, sky above), an OS1-64 in 2048-column mode on top (1.45 m above the ground) with
// its own equipment rack behind it in view: what the RELLIS-3D scans show.
void ugv_meadow(Preset& p) {
  ugv_trail(p);
  p.world.size_m = 110.0;  // one trail (a crossing one starts at 120 m)
  p.world.max_slope_deg = 15.0;
  p.world.relief_amplitude_m = 2.5;
  p.world.stems_per_ha = 500;
  p.world.open_band_m = 24.0;
  p.world.open_stems_per_ha = 12;
  p.world.shrubs_per_ha = 350;
  p.world.grass_cover = 0.9;
  p.world.grass_height_m = 0.55;
  p.world.grass_density = 5.0;
  p.world.grass_full_m = 30.0;
  p.world.overhanging_branches_per_100m = 0;
  p.world.deadwood_per_ha = 10;
  p.lidar = "os1-64-2048";
  p.T_base_lidar = pose(0.1, 0.0, 1.15, 0.0, 0.0, 0.0);
  p.body = {box(-0.7, 0.7, -0.55, 0.55, -0.15, 0.35), box(-1.65, -0.9, -0.2, 1.35, 0.7, 1.55)};  // chassis, rear rack
  p.self_returns = true;
}

// Issue 24: the featureless corridor that made the LiDAR-only odometry drift unnoticed (ugv-trail
// seed 5's start): the Warthog on a straight forest road sunk 1.2 m between uniform banks, nothing
// else within the sensor's range. Translation along the road is unobservable for any scan matcher;
// across it, the banks constrain it. 80 m of road behind the start (beyond the 60 m range).
void ugv_corridor(Preset& p) {
  ugv_trail(p);
  p.world.size_m = 300.0;
  p.world.straight_trail = true;
  p.world.trail_start_m = 80.0;
  p.world.trail_bank_m = 1.2;
  p.world.max_slope_deg = 45.0;
  p.world.relief_amplitude_m = 0.0;
  p.world.stems_per_ha = 0, p.world.shrubs_per_ha = 0, p.world.grass_cover = 0;
  p.world.rocks_per_ha = 0, p.world.deadwood_per_ha = 0, p.world.overhanging_branches_per_100m = 0;
  p.world.walking_person = false;
}

// SimulateOptions' mounting (issue 20): height above the ground under the base, pitch, and the
// body cut below the sensor where it would enclose it (a lower mount sits on the chassis).
void apply_mounting(Preset& p, const SimulateOptions& opt) {
  if (opt.self_returns >= 0) p.self_returns = opt.self_returns > 0;
  if (opt.mount_height_m == 0.0 && opt.mount_pitch_deg == 0.0) return;
  Eigen::Vector3d t = p.T_base_lidar.translation();
  if (opt.mount_height_m != 0.0) {
    if (opt.mount_height_m < 0.1) throw Error("mount height must be at least 0.1 m");
    t.z() = opt.mount_height_m - p.trajectory.base_height_m;
  }
  p.T_base_lidar = SE3(p.T_base_lidar.so3() * SO3::from_rpy(0.0, opt.mount_pitch_deg * std::numbers::pi / 180.0, 0.0), t);
  std::vector<BodyBox> kept;
  for (BodyBox b : p.body) {
    const bool under = t.x() > b.lo.x() - 0.1 && t.x() < b.hi.x() + 0.1 && t.y() > b.lo.y() - 0.1 && t.y() < b.hi.y() + 0.1;
    if (under && b.hi.z() > t.z() - 0.1) b.hi.z() = t.z() - 0.1;
    if (b.hi.z() > b.lo.z()) kept.push_back(b);
  }
  p.body = kept;
}

}  // namespace

Preset preset(const std::string& name) {
  Preset p;
  p.name = name;
  if (name == "backpack-forest") backpack_forest(p);
  else if (name == "ugv-trail") ugv_trail(p);
  else if (name == "harvester") harvester(p);
  else if (name == "ugv-meadow") ugv_meadow(p);
  else if (name == "ugv-corridor") ugv_corridor(p);
  else {
    std::string names;
    for (const auto& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw Error("unknown preset '" + name + "' (presets: " + names + ")");
  }
  return p;
}

std::vector<std::string> preset_names() { return {"backpack-forest", "ugv-trail", "harvester", "ugv-meadow", "ugv-corridor"}; }

SimulateSummary simulate_sequence(const SimulateOptions& opt, const std::function<void(int, int)>& progress) {
  const auto t_total = std::chrono::steady_clock::now();
  if (opt.out.empty()) throw Error("simulate needs an output directory");
  if (opt.frames <= 0) throw Error("frames must be positive, got " + std::to_string(opt.frames));
  Preset p = preset(opt.preset);
  const LidarModel lidar = lidar_model(opt.lidar.empty() ? p.lidar : opt.lidar);
  apply_mounting(p, opt);
  p.world.seed = opt.seed;
  p.trajectory.loop = opt.loop;

  SimulateSummary sum;
  const auto t0 = std::chrono::steady_clock::now();
  const World world = generate_world(p.world);
  Scene scene(world);
  const double period = 1.0 / lidar.rate_hz;
  const double duration = opt.frames * period;
  const PlatformTrajectory traj = PlatformTrajectory::plan(world, p.platform, p.trajectory, duration + 1.0, opt.seed);
  sum.world_s = seconds_since(t0);

  // Everything goes into a sibling temp directory that is renamed into place at the end.
  const fs::path out(opt.out);
  const fs::path tmp = make_partial_dir(out, opt.camera);
  std::error_code ec;
  try {
    sum.imu_samples = write_imu(tmp, traj, p, duration, opt.seed);
    write_footprint(tmp, traj, world, duration);
    write_frames(tmp, scene, lidar, traj, p, opt, sum, progress);
    const io::RasterMeta raster = write_truth_rasters(tmp, world, traj, p, duration, sum);
    io::write_sequence_meta(tmp.string(), sequence_meta(p, opt, lidar, raster));
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // Replace a previous sequence only now that the new one is complete.
  fs::remove_all(out, ec);
  fs::rename(tmp, out, ec);
  if (ec) throw Error("cannot move the sequence into place: " + ec.message(), out.string());
  sum.frames = opt.frames;
  sum.duration_s = duration;
  sum.total_s = seconds_since(t_total);
  return sum;
}

}  // namespace sylva::sim
