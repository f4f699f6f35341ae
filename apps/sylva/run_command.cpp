#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <optional>
#include <future>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid_truth.hpp"
#include "lidar_input.hpp"
#include "report_util.hpp"
#include "scan_gate.hpp"
#include "scan_poses.hpp"
#include "voxel_votes.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/learning/metrics.hpp"
#include "sylva/map/scan_input.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/odometry/odometry.hpp"
#include "sylva/pipeline/bounded_queue.hpp"
#include "sylva/pipeline/topdown.hpp"
#include "sylva/ros/result_bag.hpp"
#include "sylva/viz/figures.hpp"
#include "sylva/viz/report_html.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

namespace {

// Odometry + /tf + Path, the traversability classified cloud and the final grid as ROS 2 messages
// (docs/formats.md): what Foxglove or `ros2 bag play` shows. The grid is in the map's frame.
void write_results_mcap(const std::string& path, const io::Trajectory& est, const PointCloud& classified,
                        const grid::SemanticGrid* grid) {
  ros::ResultBag bag(path);
  for (std::size_t k = 0; k < est.size(); ++k) bag.add_pose(est.stamps[k], est.poses[k]);
  PointCloud cloud;
  cloud.xyz = classified.xyz;
  cloud.stamp = est.size() ? est.stamps.back() : 0.0;
  if (const ExtraField* p = classified.extra("p_trav")) cloud.add_extra("traversability").values = p->values;
  bag.add_traversability_cloud(cloud, "odom");
  if (grid) {
    const grid::GridMap& m = grid->map();
    ros::GridLayers g;
    g.stamp = cloud.stamp;
    g.resolution = m.resolution();
    g.origin_x = m.origin().x() * m.resolution(), g.origin_y = m.origin().y() * m.resolution();
    g.rows = g.cols = m.size();
    for (const std::string& name : m.layer_names()) g.names.push_back(name), g.layers.push_back(m.unwrapped(m.layer(name)));
    bag.add_grid(g);
  }
  bag.close();
}

std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

// SIGINT sets g_stop from construction to destruction (a second Ctrl-C ends the process at once).
class SigintGuard {
 public:
  SigintGuard() {
    g_stop.store(false);
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_);
  }
  ~SigintGuard() { sigaction(SIGINT, &old_, nullptr); }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  struct sigaction old_ {};
};

double ms_between(clock_type::time_point a, clock_type::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// --config YAML: one section per stage; keys missing keep the defaults.
struct RunConfig {
  odometry::OdometryConfig odometry;
  map::MapConfig map;
  grid::GridConfig grid;
  template <class V>
  void visit(V& v) { v("odometry", odometry); v("map", map); v("grid", grid); }
};

// One frame on its way through the stages.
struct Frame {
  std::size_t index = 0;
  PointCloud cloud_L;  // re-deskewed, range-filtered, sensor frame at the scan end, with labels if any
  SE3 T_end;           // base pose at the scan end
  double t_start = 0, t_end = 0;
  std::optional<map::WorldScan> truth;  // the scan with the simulator's poses (grid metrics)
  std::vector<float> logits;          // per point of cloud_L, NaN: no score
  std::vector<std::uint16_t> classes; // per point sylva class for the grid (labels or the network's)
  clock_type::time_point t_in;
  double ms_read = 0, ms_odometry = 0, ms_redeskew = 0, ms_classification = 0;
};

std::string default_model() {
  // models/traversability.pt of the working directory, else of the source tree beside the binary (build/sylva).
  if (fs::exists("models/traversability.pt")) return "models/traversability.pt";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = exe.parent_path().parent_path() / "models" / "traversability.pt";
    if (fs::exists(p)) return p.string();
  }
  return "models/traversability.pt";
}

std::uint16_t sylva_class_of(std::uint8_t label4) {
  switch (label4) {
    case learning::kGround: return id(SemanticClass::Ground);
    case learning::kShrub: return id(SemanticClass::Shrub);
    case learning::kStem: return id(SemanticClass::Stem);
    case learning::kCanopy: return id(SemanticClass::Canopy);
    default: return id(SemanticClass::Unknown);
  }
}

}  // namespace

int run_run(const RunArgs& args) {
  const auto t_begin = clock_type::now();
  const SigintGuard sigint;
  if (args.poses != "odometry" && args.poses != "gt") throw Error("--poses must be odometry or gt", args.poses);
  if (args.scores != "model" && args.scores != "labels") throw Error("--scores must be model or labels", args.scores);
  RunConfig config;
  if (!args.config.empty()) config = load_config<RunConfig>(args.config);

  LidarInput in = open_lidar_input(args.input, "", "", "run");
  if (args.max_frames > 0) in.frames = std::min(in.frames, args.max_frames);
  const bool sequence = io::detect_kind(args.input) == io::FileKind::SylvaSequence;
  std::optional<io::SequenceMeta> meta;
  if (sequence) meta = io::read_sequence_meta(args.input);
  const double min_range = std::max(config.map.min_range, meta ? meta->lidar.min_range : 0.0);
  std::optional<io::Trajectory> gt_imu;  // the simulator's base trajectory at the IMU rate
  const std::optional<io::Trajectory> gt_trajectory =
      sequence ? ground_truth_trajectory(args.input) : std::nullopt;
  if (args.poses == "gt") {
    gt_imu = gt_trajectory;
    if (!gt_imu || gt_imu->empty()) throw Error("--poses gt needs a sylva sequence with the simulator's ground truth", args.input);
  }
  if (in.imu.empty()) config.odometry.use_imu = false;

  std::optional<learning::Classifier> classifier;
  std::string model;
  if (args.scores == "model") {
    model = args.model.empty() ? default_model() : args.model;
    learning::configure_threads();
    classifier.emplace(learning::Classifier::load(model));
  }
  // The grid (Overcoming Nature) needs the platform height: sylva sequences, or grid.robot_height.
  double robot_height = config.grid.robot_height > 0 ? config.grid.robot_height : (meta ? meta->robot_height_m : 0.0);
  const bool with_grid = !args.no_grid && robot_height > 0;
  if (!args.no_grid && !with_grid)
    std::fprintf(stderr, "sylva: note: no robot height for the grid (set grid.robot_height in --config); grid skipped\n");
  config.grid.min_range = std::max(config.grid.min_range, min_range);

  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), args.out);

  odometry::LidarInertialOdometry lio(config.odometry, in.T_base_lidar, in.T_base_imu);
  map::VdbMap vdb(config.map);
  std::optional<grid::SemanticGrid> sgrid;
  if (with_grid) sgrid.emplace(config.grid, robot_height);
  // Grid metrics (as `sylva grid`) where the simulator's truth exists; the grid then lives in the
  // ground-truth frame, the estimated poses anchored to it at the first scan.
  std::unique_ptr<GridTruth> grid_truth;
  if (sgrid && meta && gt_trajectory && !gt_trajectory->empty())
    grid_truth = GridTruth::open(args.input, *meta, gt_trajectory, config.grid, robot_height);
  std::optional<SE3> T_anchor;
  double t_first = 0, t_last = 0;
  VoxelLabelVotes votes;
  learning::Metrics class_metrics;
  bool class_metrics_used = false;
  io::Trajectory est;
  std::vector<double> t_evaluation, t_read, t_odometry, t_redeskew, t_classification, t_mapping, t_grid, t_total;
  std::size_t labelled_scans = 0, points = 0, processed = 0;
  std::vector<double> rss_every_1000, map_mb_every_1000;  // bounded memory over long runs (issue 12)

  pipeline::BoundedQueue<Frame> to_classify(args.queue_capacity), to_map(args.queue_capacity);
  std::exception_ptr error_odometry, error_classify;
  ScanGate gate;  // odometry thread only until joined
  ImuGapWarning imu_gaps;
  const auto t_pipeline = clock_type::now();

  // Stage 1: read, LIO (D4.4 §2), re-deskew with the optimised start/end poses + range filter (§3).
  std::thread odometry_thread([&] {
    try {
      std::size_t imu_next = 0;
      for (std::size_t k = 0; k < in.frames && !g_stop.load(); ++k) {
        Frame f;
        f.index = k;
        f.t_in = clock_type::now();
        std::optional<PointCloud> admitted = gate.admit(k, in.load_scan);  // bad scans: warn, skip
        if (!admitted) continue;
        PointCloud scan = std::move(*admitted);
        const auto [ts, te] = map::scan_time_span(scan);
        std::vector<ImuSample> imu;
        while (imu_next < in.imu.size() && in.imu[imu_next].t <= te + 1e-9) imu.push_back(in.imu[imu_next++]);
        const auto t1 = clock_type::now();
        SE3 T_start, T_end;
        double t_start = ts, t_end = te;
        if (gt_imu) {
          T_start = map::pose_at(gt_imu->stamps, gt_imu->poses, ts);
          T_end = map::pose_at(gt_imu->stamps, gt_imu->poses, te);
        } else {
          const odometry::FrameResult r = lio.register_frame(scan, config.odometry.use_imu ? imu : std::vector<ImuSample>{});
          T_start = r.start_pose, T_end = r.pose;
          t_start = r.start_time, t_end = r.time;
          imu_gaps.frame(k, r.time, r.imu_gap);
        }
        const auto t2 = clock_type::now();
        const PointCloud d = odometry::redeskew(transformed(scan, in.T_base_lidar), T_start, t_start, T_end, t_end, min_range,
                                                std::numeric_limits<double>::infinity(), in.T_base_lidar.translation());
        f.cloud_L = transformed(d, in.T_base_lidar.inverse());
        f.T_end = T_end;
        f.t_start = t_start, f.t_end = t_end;
        if (grid_truth && scan.has_label())
          f.truth = map::world_scan(scan, in.T_base_lidar, map::pose_at(gt_trajectory->stamps, gt_trajectory->poses, ts),
                                    map::pose_at(gt_trajectory->stamps, gt_trajectory->poses, te), config.grid.min_range);
        const auto t3 = clock_type::now();
        f.ms_read = ms_between(f.t_in, t1), f.ms_odometry = ms_between(t1, t2), f.ms_redeskew = ms_between(t2, t3);
        est.stamps.push_back(t_end);
        est.poses.push_back(T_end);
        if (!to_classify.push(std::move(f))) break;
      }
    } catch (...) {
      error_odometry = std::current_exception();
      to_map.close();
    }
    to_classify.close();
  });

  // Stage 2: per-point traversability scores (D4.4 §3): the network, or the simulator's labels.
  std::thread classify_thread([&] {
    try {
      while (std::optional<Frame> f = to_classify.pop()) {
        const auto t0 = clock_type::now();
        const PointCloud& c = f->cloud_L;
        if (classifier) {
          const learning::Classification r = classifier->classify(c);
          f->logits.resize(c.size());
          f->classes.resize(c.size());
          for (std::size_t i = 0; i < c.size(); ++i) {
            f->logits[i] = std::isfinite(r.score[i]) ? map::score_logit(r.score[i], config.map.score_clamp) : std::nanf("");
            f->classes[i] = sylva_class_of(r.label[i]);
          }
          if (c.has_label()) {
            std::vector<std::uint8_t> truth(c.size(), learning::kIgnore);
            std::vector<float> target(c.size(), std::nanf(""));
            for (std::size_t i = 0; i < c.size(); ++i) {
              if (!std::isfinite(r.score[i])) continue;  // outside the network's range gate
              truth[i] = learning::label4_from_sylva(c.label[i]);
              if (const auto t = learning::traversability_target(c.label[i])) target[i] = *t;
            }
            class_metrics.add_labels(truth, r.label);
            class_metrics.add_traversability(target, r.score);
            class_metrics_used = true;
          }
        } else {
          if (!c.has_label()) throw Error("--scores labels needs per-point labels (a simulated sequence)", args.input);
          f->logits = map::logits_from_labels(c.label, config.map.score_clamp);
          f->classes = c.label;
        }
        f->ms_classification = ms_between(t0, clock_type::now());
        if (!to_map.push(std::move(*f))) break;
      }
    } catch (...) {
      error_classify = std::current_exception();
      to_classify.close();
    }
    to_map.close();
  });

  // Stage 3 (this thread): VDB occupancy + traversability map (§4), the grid (Overcoming Nature).
  std::future<void> evaluation;  // the voxel-accuracy votes of the last labelled frame
  try {
    while (std::optional<Frame> f = to_map.pop()) {
      const auto t0 = clock_type::now();
      const SE3 T_world_lidar = f->T_end * in.T_base_lidar;
      std::vector<Eigen::Vector3d> world(f->cloud_L.size());
      for (std::size_t i = 0; i < world.size(); ++i) world[i] = T_world_lidar * f->cloud_L.xyz[i];
      const Eigen::Vector3d origin = T_world_lidar.translation();
      vdb.integrate(world, origin, f->logits);
      const auto t_votes = clock_type::now();
      if (f->cloud_L.has_label()) {  // ground truth of the voxel accuracy (not part of the system)
        // Off the map thread's path, beside the grid: the votes need only the voxel keys, not the
        // map's state; one task at a time, so votes and t_evaluation see no concurrent writer.
        if (evaluation.valid()) evaluation.get();
        evaluation = std::async(std::launch::async, [&votes, &vdb, &t_evaluation, points = world,
                                                     labels = f->cloud_L.label, origin, range = config.map.max_range] {
          const auto t = clock_type::now();
          votes.add(vdb, points, labels, origin, range);
          t_evaluation.push_back(ms_between(t, clock_type::now()));
        });
        ++labelled_scans;
      }
      const auto t1 = clock_type::now();
      if (processed == 0) t_first = f->t_start;
      t_last = f->t_end;
      if (sgrid) {
        SE3 T_grid;  // estimated world -> ground-truth world (identity without truth or with --poses gt)
        if (grid_truth && !gt_imu) {
          if (!T_anchor) T_anchor = map::pose_at(gt_trajectory->stamps, gt_trajectory->poses, f->t_end) * f->T_end.inverse();
          T_grid = *T_anchor;
        }
        PointCloud cloud;
        cloud.xyz = std::move(world);
        for (Eigen::Vector3d& p : cloud.xyz) p = T_grid * p;
        cloud.label = std::move(f->classes);
        sgrid->integrate(cloud, T_grid * origin);
        sgrid->update((T_grid * f->T_end).translation());
        if (grid_truth) grid_truth->add(*sgrid, f->truth ? *f->truth : map::WorldScan{});
        t_grid.push_back(ms_between(t1, clock_type::now()));
      }
      t_mapping.push_back(ms_between(t0, t_votes));
      t_read.push_back(f->ms_read), t_odometry.push_back(f->ms_odometry), t_redeskew.push_back(f->ms_redeskew);
      t_classification.push_back(f->ms_classification);
      t_total.push_back(ms_between(f->t_in, clock_type::now()));
      points += f->cloud_L.size();
      ++processed;
      if (processed % 1000 == 0) {
        rss_every_1000.push_back(current_rss_mb()), map_mb_every_1000.push_back(vdb.memory_mb());
        if (args.progress)
          std::fprintf(stderr, "\nrun: frame %zu, RSS %.0f MB, map %.0f MB\n", processed, rss_every_1000.back(),
                       map_mb_every_1000.back());
      }
      if (args.progress) std::fprintf(stderr, "\rrun: frame %zu/%zu", processed, in.frames);
    }
    if (evaluation.valid()) evaluation.get();
  } catch (...) {
    to_map.close();
    to_classify.close();
    odometry_thread.join();
    classify_thread.join();
    if (evaluation.valid()) evaluation.wait();
    throw;
  }
  odometry_thread.join();
  classify_thread.join();
  if (args.progress) std::fprintf(stderr, "\n");
  if (error_odometry) std::rethrow_exception(error_odometry);
  if (error_classify) std::rethrow_exception(error_classify);
  const bool interrupted = g_stop.load();
  const double wall_s = std::chrono::duration<double>(clock_type::now() - t_pipeline).count();
  if (processed == 0)
    throw Error(interrupted ? "interrupted before the first frame was processed" : "no scan could be processed", args.input);
  est.stamps.resize(processed), est.poses.resize(processed);

  // Outputs (each written atomically).
  const fs::path out(args.out);
  io::write_tum((out / "trajectory.tum").string(), est);
  const std::vector<map::OccupiedVoxel> occupied = vdb.occupied_voxels();
  vdb.save((out / "map.vdb").string());
  const PointCloud classified = map::classified_cloud(vdb);
  io::write_ply((out / "map.ply").string(), classified);
  if (!args.mcap.empty()) write_results_mcap(args.mcap, est, classified, sgrid ? &*sgrid : nullptr);
  io::write_png((out / "traversability.png").string(), pipeline::traversability_image(occupied));
  const std::optional<io::Trajectory> truth = !in.gt.empty() && !gt_imu ? std::optional(io::read_tum(in.gt)) : std::nullopt;
  viz::write_map_figures(args.out, occupied, config.map.voxel_size, est, truth);  // figures/ (issue 11)

  json report;
  report["sylva_version"] = SYLVA_VERSION;
  report["input"] = args.input;
  report["frames"] = processed;
  report["frames_in_input"] = in.frames;
  report["frames_skipped"] = gate.report();
  report["imu_gap_frames"] = imu_gaps.frames();
  report["interrupted"] = interrupted;
  report["poses"] = args.poses;
  report["scores"] = args.scores;
  if (classifier) report["model"] = model;
  report["timing_ms"] = {{"read", stats_ms(t_read)},       {"odometry", stats_ms(t_odometry)},
                         {"redeskew", stats_ms(t_redeskew)}, {"classification", stats_ms(t_classification)},
                         {"mapping", stats_ms(t_mapping)}, {"total", stats_ms(t_total)}};
  if (sgrid) report["timing_ms"]["grid"] = stats_ms(t_grid);
  if (!t_evaluation.empty()) report["timing_ms"]["evaluation"] = stats_ms(t_evaluation);
  report["hz"] = double(processed) / wall_s;
  report["wall_s"] = wall_s;
  report["startup_s"] = std::chrono::duration<double>(t_pipeline - t_begin).count();
  report["pipeline"] = {{"threads", 3},
                        {"queue_capacity", args.queue_capacity},
                        {"queue_high_water", {{"classification", to_classify.high_water()}, {"mapping", to_map.high_water()}}}};
  if (!in.gt.empty() && !gt_imu) {
    try {
      report["odometry"] = odometry_metrics_block(io::read_tum(in.gt), est);
    } catch (const Error& e) {  // e.g. a standing start: no SE(3) alignment of a point-like path
      std::fprintf(stderr, "sylva: warning: no trajectory metrics: %s\n", e.message().c_str());
    }
  }
  if (class_metrics_used) {
    json iou;
    for (int c = 0; c < 4; ++c) iou[learning::label4_name(c)] = class_metrics.iou(c);
    report["classification"] = {{"miou", class_metrics.miou()},
                                {"iou", iou},
                                {"traversability_accuracy", class_metrics.traversability_accuracy()}};
  }
  const VoxelAccuracy acc = votes.evaluate(vdb, occupied);
  report["map"] = {{"voxels_occupied", occupied.size()},
                   {"voxels_known", vdb.num_known()},
                   {"voxels_traversable", acc.traversable},
                   {"memory_mb", vdb.memory_mb()},
                   {"voxel_size_m", config.map.voxel_size},
                   {"max_range_m", config.map.max_range},
                   {"points", points}};
  if (labelled_scans > 0) {
    report["map"]["voxel_traversability_accuracy"] = acc.accuracy();
    report["map"]["voxels_evaluated"] = acc.evaluated;
    report["map"]["traversability_input"] = classifier ? "network scores" : "ground-truth class scores";
  }
  if (sgrid) {
    report["grid"] = {{"resolution_m", config.grid.resolution}, {"length_m", config.grid.length},
                      {"robot_height_m", robot_height}, {"semantics", classifier ? "network" : "labels"}};
    if (grid_truth) report["grid"].update(grid_truth->finish(args.out, t_first, t_last));
  }
  report["peak_rss_mb"] = peak_rss_mb();
  report["rss_mb_every_1000_frames"] = rss_every_1000;
  report["map_mb_every_1000_frames"] = map_mb_every_1000;
  write_file_atomic((out / "report.json").string(), report.dump(2) + "\n");
  viz::write_report_html(args.out, report, est, truth);

  const json& t = report["timing_ms"];
  char grid_ms[32] = "";
  if (sgrid) std::snprintf(grid_ms, sizeof grid_ms, ", grid %.1f", t["grid"]["mean"].get<double>());
  std::printf("sylva run: %zu frames%s, %.1f Hz end to end (ms/frame: odometry %.1f, classification %.1f, mapping %.1f%s), %.0f MB peak\n",
              processed, interrupted ? " (interrupted)" : "", report["hz"].get<double>(), t["odometry"]["mean"].get<double>(),
              t["classification"]["mean"].get<double>(), t["mapping"]["mean"].get<double>(), grid_ms,
              report["peak_rss_mb"].get<double>());
  if (report.contains("grid") && report["grid"].contains("obstacle_recall"))
    std::printf("  grid: false obstacles %.2f %%, obstacle recall %.4f, steep cells %zu -> %zu\n",
                report["grid"]["false_obstacle_percent"].get<double>(), report["grid"]["obstacle_recall"].get<double>(),
                report["grid"]["steep_cells_standard"].get<std::size_t>(), report["grid"]["steep_cells_merged"].get<std::size_t>());
  if (report.contains("odometry"))
    std::printf("  ATE %.3f m (SE(3) aligned), RPE %.2f %% over %.1f m\n", report["odometry"]["ate_rmse_m"].get<double>(),
                report["odometry"]["rpe_percent"].get<double>(), report["odometry"]["path_length_m"].get<double>());
  if (report["map"].contains("voxel_traversability_accuracy"))
    std::printf("  voxel traversability accuracy %.4f over %zu voxels (%s), %zu occupied voxels, %.1f MB\n",
                acc.accuracy(), acc.evaluated, report["map"]["traversability_input"].get<std::string>().c_str(),
                occupied.size(), vdb.memory_mb());
  std::printf("  outputs: %s/{trajectory.tum, map.vdb, map.ply, traversability.png, figures/, report.json, report.html}\n", args.out.c_str());
  return 0;
}

}  // namespace sylva::app
