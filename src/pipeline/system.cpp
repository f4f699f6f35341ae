#include "sylva/pipeline/system.hpp"

#include <chrono>
#include <filesystem>

#include "outputs.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/eval/timing.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/pipeline/classification_stage.hpp"
#include "sylva/pipeline/fusion_stage.hpp"
#include "sylva/pipeline/grid_stage.hpp"
#include "sylva/pipeline/map_stage.hpp"
#include "sylva/pipeline/observers.hpp"
#include "sylva/pipeline/odometry_stage.hpp"
#include "sylva/pipeline/runner.hpp"
#include "sylva/viz/report_html.hpp"

namespace sylva::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

const char* to_string(Command c) {
  switch (c) {
    case Command::Odometry: return "odometry";
    case Command::Classify: return "classify";
    case Command::Fuse: return "fuse";
    case Command::Map: return "map";
    case Command::Grid: return "grid";
    case Command::Run: return "run";
  }
  return "?";
}

std::string default_model_path() {
  if (fs::exists("models/traversability.pt")) return "models/traversability.pt";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);  // build/sylva -> models/ of the source tree
  if (!ec) {
    const fs::path p = exe.parent_path().parent_path() / "models" / "traversability.pt";
    if (fs::exists(p)) return p.string();
  }
  return "models/traversability.pt";
}

namespace {

// What a command runs, decided from the request and what the source holds.
struct Plan {
  std::string poses;    // odometry | gt | none | FILE
  std::string scores;   // model | labels | none
  bool fusion = false, classification = false, map = false, grid = false;
  GridSemantics semantics = GridSemantics::Labels;
  double robot_height = 0.0;
};

std::string resolve_poses(const SystemRequest& r, const SourceInfo& s) {
  if (r.poses != "auto") return r.poses;
  if (r.command == Command::Classify) return "none";
  if (r.command == Command::Fuse) return s.truth.base_trajectory ? "gt" : "none";
  return "odometry";
}

std::string resolve_scores(const SystemRequest& r) {
  if (r.scores != "auto") return r.scores;
  if (r.command == Command::Map) return "labels";
  if (r.command == Command::Run || r.command == Command::Classify) return "model";
  return "none";
}

GridSemantics resolve_semantics(const SystemRequest& r, const SourceInfo& s, const std::string& scores) {
  if (r.semantics == "camera") return GridSemantics::Camera;
  if (r.semantics == "network") return GridSemantics::Network;
  if (r.semantics == "labels") return GridSemantics::Labels;
  if (r.semantics == "geometry") return GridSemantics::Geometry;
  if (r.semantics != "auto") throw Error("semantics must be auto, camera, network, labels or geometry", r.semantics);
  if (r.command == Command::Grid) return GridSemantics::Labels;
  if (r.camera && !s.cameras.empty()) return GridSemantics::Camera;
  return scores == "model" ? GridSemantics::Network : GridSemantics::Labels;
}

Plan make_plan(const SystemRequest& r, const SourceInfo& s, WarningSink note) {
  Plan p;
  p.poses = resolve_poses(r, s);
  p.scores = resolve_scores(r);
  const Command c = r.command;
  p.classification = (c == Command::Classify || c == Command::Map || c == Command::Run) && p.scores != "none";
  p.map = c == Command::Map || c == Command::Run;
  // The grid (Overcoming Nature) needs the platform height: the source's, or grid.robot_height.
  p.robot_height = r.config.grid.robot_height > 0 ? r.config.grid.robot_height : s.robot_height;
  p.grid = c == Command::Grid || (c == Command::Run && r.grid);
  if (p.grid && !(p.robot_height > 0)) {
    if (c == Command::Grid) throw Error("no robot height: set grid.robot_height in --config", r.input);
    note("no robot height for the grid (set grid.robot_height in --config); grid skipped");
    p.grid = false;
  }
  if (p.grid) p.semantics = resolve_semantics(r, s, p.scores);
  if (p.grid && p.semantics == GridSemantics::Network && p.scores != "model")
    throw Error("grid semantics from the network need --scores model");
  p.fusion = c == Command::Fuse || (p.grid && p.semantics == GridSemantics::Camera);
  if (p.fusion && s.cameras.empty())
    throw Error(c == Command::Grid ? "--semantics camera needs a sequence with camera images"
                                   : "camera fusion needs a recording with camera images",
                r.input);
  return p;
}

std::unique_ptr<OdometryStage> make_pose_stage(const SystemRequest& r, const Plan& p, const SourceInfo& s,
                                               const FrameSource& source) {
  OdometryStage::Options o;
  o.make_cloud = r.command != Command::Odometry;
  o.min_range = std::max(r.config.map.min_range, s.lidar_min_range);
  o.keep_scan = r.command != Command::Classify;
  if (p.poses == "odometry") {
    odometry::OdometryConfig oc = r.config.odometry;
    if (!r.use_imu || source.imu().empty()) oc.use_imu = false;
    return OdometryStage::lio(oc, s, o);
  }
  if (p.poses == "none") return OdometryStage::none(o);
  if (p.poses == "gt") {
    if (!s.truth.base_trajectory || s.truth.base_trajectory->empty())
      throw Error("--poses gt needs a sylva sequence with the simulator's ground truth", r.input);
    return OdometryStage::trajectory(*s.truth.base_trajectory, s, o);
  }
  io::Trajectory t = io::read_tum(p.poses);
  if (t.empty()) throw Error("the trajectory holds no poses", p.poses);
  return OdometryStage::trajectory(std::move(t), s, o);
}

// The stages and observers of one command, wired.
struct Pipeline {
  Runner runner;
  OdometryStage* pose = nullptr;
  ClassificationStage* classification = nullptr;
  MapStage* map = nullptr;
  GridStage* grid = nullptr;
  TrajectoryRecorder trajectory;
  std::unique_ptr<TimingRecorder> timing;
  ClassificationEvaluator classes;
  std::unique_ptr<VoxelEvaluator> voxels;
  std::unique_ptr<GridEvaluator> grid_truth;
  FusionRecorder fusion;
  std::vector<std::unique_ptr<FrameCallback>> callbacks;
  std::string model;
  Pipeline(const FrameSource& source, const SystemRequest& r, const SystemCallbacks& cb)
      : runner(source, r.config.runner, RunnerCallbacks{cb.warning, cb.stop}),
        trajectory(source.info(), r.evaluate && resolve_poses(r, source.info()) == "odometry") {}
};

void add_stages(Pipeline& P, const SystemRequest& r, const Plan& p, const FrameSource& source) {
  const SourceInfo& s = source.info();
  std::vector<StageId> timed = {StageId::Read};
  P.pose = static_cast<OdometryStage*>(&P.runner.add(make_pose_stage(r, p, s, source)));
  if (p.poses != "none") timed.push_back(StageId::Odometry);
  if (p.poses != "none" && r.command != Command::Odometry) timed.push_back(StageId::Redeskew);
  if (p.fusion) {
    P.runner.add(std::make_unique<FusionStage>(r.config.fusion, r.config.segmentation, s));
    timed.push_back(StageId::Segmentation), timed.push_back(StageId::Fusion);
  }
  if (p.classification) {
    if (p.scores == "model") {
      P.model = r.model.empty() ? default_model_path() : r.model;
      learning::configure_threads();
      P.classification = static_cast<ClassificationStage*>(
          &P.runner.add(std::make_unique<ClassificationStage>(learning::Classifier::load(P.model), s)));
    } else if (p.scores == "labels") {
      P.classification = static_cast<ClassificationStage*>(&P.runner.add(ClassificationStage::from_labels(r.command == Command::Run)));
    } else {
      throw Error("--scores must be model, labels or none", p.scores);
    }
    timed.push_back(StageId::Classification);
  }
  if (p.map) {
    P.map = static_cast<MapStage*>(&P.runner.add(std::make_unique<MapStage>(r.config.map, s)));
    timed.push_back(StageId::Mapping);
  }
  if (p.grid) {
    grid::GridConfig gc = r.config.grid;
    gc.min_range = std::max(gc.min_range, std::max(r.config.map.min_range, s.lidar_min_range));
    P.grid = static_cast<GridStage*>(&P.runner.add(std::make_unique<GridStage>(gc, p.robot_height, p.semantics, s)));
    timed.push_back(StageId::Grid);
  }
  P.timing = std::make_unique<TimingRecorder>(timed);
}

// Evaluation against the source's truth, where it has some.
void add_evaluation(Pipeline& P, const Plan& p, const SourceInfo& s, const SystemRequest& r) {
  P.runner.observe(P.trajectory);
  P.runner.observe(*P.timing);
  if (!r.evaluate) return;
  if (P.classification && P.classification->network()) P.runner.observe(P.classes);
  if (P.map) P.runner.observe(*(P.voxels = std::make_unique<VoxelEvaluator>(P.map->map())));
  if (p.fusion) P.runner.observe(P.fusion);
  if (!P.grid || !s.truth.base_trajectory || !s.truth.sequence || s.truth.grid_truth_dir.empty()) return;
  grid::GridConfig gc = r.config.grid;
  gc.min_range = std::max(gc.min_range, std::max(r.config.map.min_range, s.lidar_min_range));
  auto truth = eval::GridTruth::open(s.truth.grid_truth_dir, *s.truth.sequence, gc, p.robot_height);
  if (!truth) return;
  // The grid lives in the simulator's frame: estimated poses anchored to it at the first scan.
  if (p.poses == "odometry") {
    const io::Trajectory& gt = *s.truth.base_trajectory;
    P.grid->set_anchor([&gt](const Frame& f) -> std::optional<SE3> {
      return io::pose_at(gt, f.t_end) * f.T_end.inverse();
    });
  }
  P.grid->snapshot_layers(eval::GridTruth::recorded_layers());
  P.grid_truth = std::make_unique<GridEvaluator>(std::move(truth), s, gc.min_range);
  P.runner.observe(*P.grid_truth);
}

// Per-frame files (classify, fuse) and progress.
void add_frame_outputs(Pipeline& P, const SystemRequest& r, const FrameSource& source, const SystemCallbacks& cb) {
  const fs::path out(r.out);
  if (r.command == Command::Classify) {
    fs::create_directories(out / "scores"), fs::create_directories(out / "labels");
    P.callbacks.push_back(std::make_unique<FrameCallback>([o = r.out](const Frame& f) { write_frame_scores(o, f); }));
  }
  if (r.command == Command::Fuse) {
    const bool single = source.info().kind == "scan file";
    if (!single) fs::create_directories(out / "fused"), fs::create_directories(out / "overlay");
    const CameraInfo cam = source.info().cameras.front();
    P.callbacks.push_back(std::make_unique<FrameCallback>([o = r.out, cam, single, by_class = r.overlay_colour != "range"](const Frame& f) {
      if (f.images.empty()) return;
      fusion::CameraModel m = cam.model;
      if (m.width == 0 && m.height == 0) m.width = f.images.back().images.rgb.width, m.height = f.images.back().images.rgb.height;
      write_frame_fusion(o, f, m, cam.T_camera_lidar, by_class, single);
    }));
  }
  if (cb.progress) {
    const std::size_t n = r.max_frames > 0 ? std::min(r.max_frames, source.info().frames) : source.info().frames;
    P.callbacks.push_back(std::make_unique<FrameCallback>([&cb, n, done = std::size_t(0)](const Frame&) mutable {
      cb.progress(++done, n);
    }));
  }
  for (auto& c : P.callbacks) P.runner.observe(*c);
}

json base_report(const SystemRequest& r, const SourceInfo& s, const RunStats& stats, double startup_s, const Plan& p,
                 const Pipeline& P) {
  json j;
  j["sylva_version"] = SYLVA_VERSION;
  j["command"] = to_string(r.command);
  j["input"] = r.input;
  j["source"] = s.kind;
  j["frames"] = stats.processed;
  j["frames_in_input"] = stats.frames_in_input;
  j["frames_skipped"] = stats.skipped;
  j["imu_gap_frames"] = stats.imu_gap_frames;
  j["interrupted"] = stats.interrupted;
  j["poses"] = p.poses;
  if (p.classification) j["scores"] = p.scores;
  if (!P.model.empty()) j["model"] = P.model;
  j["hz"] = double(stats.processed) / stats.wall_s;
  j["wall_s"] = stats.wall_s;
  j["startup_s"] = startup_s;
  // CPU per frame (ms, mean): what each stage costs on all the threads it uses (issue 22).
  j["cpu_ms"] = json::object();
  for (std::size_t k = 0; k < kStageCount; ++k)
    if (stats.stage_cpu_ms[k] > 0.0) j["cpu_ms"][stage_name(StageId(k))] = {{"mean", stats.stage_cpu_ms[k] / double(stats.processed)}};
  j["cpu_ms"]["total"] = {{"mean", stats.cpu_ms_total / double(stats.processed)}};
  j["pipeline"] = {{"threads", stats.threads},
                   {"queue_capacity", r.config.runner.queue_capacity},
                   {"queue_high_water", stats.queue_high_water}};
  return j;
}

void odometry_blocks(json& j, const Pipeline& P, const RunStats& stats) {
  const odometry::LidarInertialOdometry* lio = P.pose->odometry();
  if (!lio) return;
  j["imu"]["used"] = P.pose->uses_imu();
  j["imu"]["gap_frames"] = stats.imu_gap_frames;
  j["icp"]["local_map_voxels"] = lio->local_map().num_voxels();
  j["icp"]["local_map_points"] = lio->local_map().num_points();
}

// map.vdb, map.ply, figures/ and the report's "map" block.
void map_outputs(json& j, const SystemRequest& r, const Pipeline& P, const Plan& p, const io::Trajectory& est,
                 const std::optional<io::Trajectory>& truth) {
  map::VdbMap& vdb = P.map->map();
  // The figures look within robot height above the ground: the platform's, else 1 m.
  const double robot_height = p.robot_height > 0 ? p.robot_height : 1.0;
  TiledMap tiled;  // a windowed map's tiles (issue 22), else the whole map in memory
  if (vdb.windowed()) tiled = write_tiled_map(r.out, vdb, est, truth, robot_height);
  else tiled.occupied = write_map(r.out, vdb, est, truth, robot_height), tiled.known = vdb.num_known(), tiled.memory_mb = vdb.memory_mb();
  const std::vector<map::OccupiedVoxel>& occupied = tiled.occupied;
  eval::VoxelAccuracy acc;
  if (P.voxels) acc = P.voxels->evaluate(occupied);
  else
    for (const map::OccupiedVoxel& v : occupied) acc.traversable += v.p_traversability > 0.5f;
  j["map"] = {{"voxels_occupied", occupied.size()}, {"voxels_known", tiled.known},
              {"voxels_traversable", acc.traversable}, {"memory_mb", tiled.memory_mb},
              {"voxel_size_m", vdb.config().voxel_size}, {"max_range_m", vdb.config().max_range},
              {"points", P.map->points()}, {"simd", map::to_string(vdb.simd())}};
  if (vdb.windowed()) {
    const map::VdbMap::WindowStats w = vdb.window_stats();
    j["map"]["window"] = {{"radius_m", vdb.config().window.radius}, {"tiles", tiled.tiles},
                          {"tiles_written", w.tiles_written}, {"tiles_read", w.tiles_read}};
  }
  if (P.voxels && P.voxels->used()) {
    j["map"]["voxel_traversability_accuracy"] = acc.accuracy();
    j["map"]["voxels_evaluated"] = acc.evaluated;
    j["map"]["traversability_input"] =
        P.classification && P.classification->network() ? "network scores" : "ground-truth class scores";
  }
}

void grid_outputs(json& j, const SystemRequest& r, const Pipeline& P, const Plan& p) {
  const grid::SemanticGrid& g = P.grid->grid();
  j["grid"] = {{"resolution_m", g.config().resolution}, {"length_m", g.config().length},
               {"robot_height_m", p.robot_height}, {"semantics", to_string(p.semantics)}, {"points", P.grid->points()}};
  if (r.command == Command::Grid) j["semantics"] = to_string(p.semantics);
  write_grid_layers((fs::path(r.out) / "layers").string(), g.map());
  if (P.grid_truth) {
    P.grid_truth->finish(j);
    write_grid_truth((fs::path(r.out) / "map").string(), *P.grid_truth->result());
  }
}

void classify_blocks(json& j, const Pipeline& P) {
  if (const learning::Classifier* net = P.classification->network()) j["parameters"] = net->parameter_count();
  j["scans"] = j["frames"];
  j["points"] = P.classification->points();
  // Before the contract's classification block existed, classify wrote this key at the top.
  if (j.contains("classification")) j["traversability_accuracy"] = j["classification"]["traversability_accuracy"];
}

// fuse works on camera frames: one whose image could not be read is a skipped frame there.
void fuse_frames(json& j, const Pipeline& P, const RunStats& stats) {
  if (P.fusion.fused_frames() == 0) throw Error("no camera frame could be read", j["input"].get<std::string>());
  j["frames"] = P.fusion.fused_frames();
  json& skipped = j["frames_skipped"];
  const std::size_t n = stats.images_unreadable.size();
  if (n == 0) return;
  skipped["count"] = skipped["count"].get<std::size_t>() + n;
  skipped["by_reason"]["camera image unreadable"] = n;
  for (std::size_t k : stats.images_unreadable)
    if (skipped["frames"].size() < 100) skipped["frames"].push_back(k);
}

json finish_command(const SystemRequest& r, const FrameSource& source, const RunStats& stats, double startup_s,
                    Pipeline& P, const Plan& p, const SystemCallbacks& cb) {
  const SourceInfo& s = source.info();
  json j = base_report(r, s, stats, startup_s, p, P);
  P.trajectory.finish(j);
  for (const std::string& n : P.trajectory.notes()) cb.warning(n);
  P.timing->finish(j);
  if (P.classification && P.classification->network()) P.classes.finish(j);
  if (p.fusion) P.fusion.finish(j), j["fusion"]["segmentation"] = r.config.segmentation.backend;
  if (r.command == Command::Fuse) fuse_frames(j, P, stats);
  odometry_blocks(j, P, stats);
  const io::Trajectory& est = P.trajectory.trajectory();
  std::optional<io::Trajectory> truth;
  if (!s.truth.scan_end_poses.empty() && p.poses == "odometry") truth = io::read_tum(s.truth.scan_end_poses);
  const fs::path out(r.out);
  if (r.command == Command::Odometry || r.command == Command::Run) write_trajectory(r.out, est, r.command == Command::Odometry);
  if (r.command == Command::Odometry && !P.trajectory.frames_csv().empty())
    write_file_atomic((out / "frames.csv").string(), P.trajectory.frames_csv());
  if (P.map) map_outputs(j, r, P, p, est, truth);
  if (P.grid) grid_outputs(j, r, P, p);
  if (r.command == Command::Classify) classify_blocks(j, P);
  if (!r.mcap.empty()) write_results_mcap(r.mcap, est, P.map ? &P.map->map() : nullptr, P.grid ? &P.grid->grid() : nullptr,
                                        P.trajectory.covariances());
  j["peak_rss_mb"] = eval::peak_rss_mb();
  write_file_atomic((out / "report.json").string(), j.dump(2) + "\n");
  if (P.map || P.grid) viz::write_report_html(r.out, j, est, truth);
  return j;
}

}  // namespace

json run_command(const SystemRequest& r, const SystemCallbacks& cb) {
  const auto t_begin = clock_type::now();
  validate(r.config);
  const std::unique_ptr<FrameSource> source = open_source(r.input, r.source);
  for (const std::string& n : source->info().notes) cb.note(n);
  for (const std::string& w : source->info().warnings) cb.warning(w);
  const Plan plan = make_plan(r, source->info(), cb.note);
  std::error_code ec;
  fs::create_directories(r.out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), r.out);
  Pipeline P(*source, r, cb);
  add_stages(P, r, plan, *source);
  add_evaluation(P, plan, source->info(), r);
  add_frame_outputs(P, r, *source, cb);
  const double startup_s = std::chrono::duration<double>(clock_type::now() - t_begin).count();
  const RunStats stats = P.runner.run(r.max_frames);
  if (stats.processed == 0)
    throw Error(stats.interrupted ? "interrupted before the first frame was processed" : "no scan could be processed", r.input);
  return finish_command(r, *source, stats, startup_s, P, plan, cb);
}

}  // namespace sylva::pipeline
