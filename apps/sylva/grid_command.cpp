#include "grid_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "report_util.hpp"
#include "grid_truth.hpp"
#include "scan_poses.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/segmentation.hpp"
#include "sylva/fusion/sequence_input.hpp"
#include "sylva/grid/evaluation.hpp"
#include "sylva/grid/semantic_grid.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/image.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/map/scan_input.hpp"
#include "sylva/viz/report_html.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

}  // namespace

int run_grid(const GridArgs& args) {
  const auto t_begin = clock_type::now();
  if (io::detect_kind(args.input) != io::FileKind::SylvaSequence)
    throw Error("grid reads a sylva sequence directory", args.input);
  if (args.semantics != "labels" && args.semantics != "camera")
    throw Error("--semantics must be labels or camera", args.semantics);
  const io::SequenceMeta meta = io::read_sequence_meta(args.input);
  grid::GridConfig config;
  if (!args.config.empty()) config = load_config<grid::GridConfig>(args.config);
  config.min_range = std::max(config.min_range, meta.lidar.min_range);
  const double robot_height = config.robot_height > 0 ? config.robot_height : meta.robot_height_m;
  if (!(robot_height > 0)) throw Error("no robot height: set robot_height in the grid config", args.input);
  const SE3 T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
  const std::size_t frames =
      args.frames > 0 ? std::min<std::size_t>(std::size_t(args.frames), std::size_t(meta.frames)) : std::size_t(meta.frames);
  if (frames == 0) throw Error("the sequence holds no scans", args.input);

  ScanPoses poses(args.input, meta, args.poses);
  // --semantics camera: ON §IV-A image-LiDAR fusion of each scan with its camera frame
  // (sylva_fusion, segmentation back end: the simulator's class images).
  std::vector<double> camera_times;
  std::unique_ptr<fusion::Segmenter> segmenter;
  const fusion::FusionConfig fusion_config;
  fusion::FusionStats fusion_total;
  std::vector<double> t_fusion;
  std::size_t agreement_num = 0;
  if (args.semantics == "camera") {
    if (!meta.camera.enabled) throw Error("--semantics camera needs a sequence with camera images", args.input);
    camera_times = fusion::read_camera_times(args.input);
    segmenter = fusion::make_segmenter(fusion::SegmentationConfig{});
  }
  // Ground truth (simulator): base trajectory for the truth cloud and for anchoring estimated
  // poses to the ground-truth frame at the first scan; rasters and footprint for the metrics.
  const std::optional<io::Trajectory> gt = ground_truth_trajectory(args.input);
  std::unique_ptr<GridTruth> truth = GridTruth::open(args.input, meta, gt, config, robot_height);
  std::error_code ec;
  fs::create_directories(fs::path(args.out) / "layers", ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), args.out);

  grid::SemanticGrid sgrid(config, robot_height);
  std::optional<SE3> T_anchor;  // estimated world -> ground-truth world
  std::vector<double> t_grid, t_total;
  double t_first = 0, t_last = 0;
  std::size_t points = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    const auto t0 = clock_type::now();
    PointCloud scan = io::read_sequence_scan(args.input, int(k)).cloud;
    remove_non_finite(scan);
    const auto [ts, te] = map::scan_time_span(scan);
    if (k == 0) t_first = ts;
    t_last = te;
    auto [T_start, T_end] = poses.next(scan);
    if (poses.odometry() && gt) {
      if (!T_anchor) T_anchor = map::pose_at(gt->stamps, gt->poses, te) * T_end.inverse();
      T_start = *T_anchor * T_start, T_end = *T_anchor * T_end;
    }
    const ExtraField* confidence = nullptr;
    PointCloud fused;
    if (segmenter) {
      const auto tf = clock_type::now();
      const auto pose_at_t = [&](double t) {
        return interpolate(T_start, T_end, te > ts ? std::clamp((t - ts) / (te - ts), 0.0, 1.0) : 1.0);
      };
      const fusion::SequenceFrame f = fusion::load_sequence_frame(args.input, meta, int(k), camera_times, pose_at_t);
      fusion::FusionStats st;
      fused = fusion::fuse(f.scan, f.T_camera_lidar, f.camera, segmenter->segment(f.images), fusion_config, &st);
      if (fused.size() != scan.size()) throw Error("fused scan differs in size from the scan", io::sequence_scan_path(args.input, int(k)));
      t_fusion.push_back(ms_since(tf));
      fusion_total.input_points += st.input_points, fusion_total.projected_points += st.projected_points;
      if (st.label_agreement) {
        fusion_total.agreement_points += st.agreement_points;
        agreement_num += std::size_t(std::lround(*st.label_agreement * double(st.agreement_points)));
      }
      confidence = fused.extra("confidence");
    }
    // min_range 0: one world point per scan point (the grid drops close points itself).
    const map::WorldScan w = map::world_scan(scan, T_base_lidar, T_start, T_end, 0.0);
    PointCloud cloud;  // the semantic point cloud, world frame
    cloud.xyz = w.points;
    if (segmenter) {
      cloud.label = fused.label;
      if (confidence) cloud.add_extra("confidence").values = confidence->values;
    } else {
      cloud.label = w.labels;
    }
    const auto t1 = clock_type::now();
    sgrid.integrate(cloud, w.origin);
    sgrid.update(T_end.translation());
    t_grid.push_back(ms_since(t1));
    t_total.push_back(ms_since(t0));
    points += cloud.size();
    if (truth) {
      // Truth: the scan moved with the ground-truth poses (GridTruth::add).
      const map::WorldScan* truth_scan = &w;
      map::WorldScan w_gt;
      if (args.poses != "gt" && !w.labels.empty()) {
        w_gt = map::world_scan(scan, T_base_lidar, map::pose_at(gt->stamps, gt->poses, ts),
                               map::pose_at(gt->stamps, gt->poses, te), config.min_range);
        truth_scan = &w_gt;
      }
      truth->add(sgrid, *truth_scan);
    }
    if (args.progress) std::fprintf(stderr, "\rgrid: frame %zu/%zu", k + 1, frames);
  }
  if (args.progress) std::fprintf(stderr, "\n");
  const double wall_s = std::chrono::duration<double>(clock_type::now() - t_begin).count();

  // Final window layers.
  const grid::GridMap& m = sgrid.map();
  const fs::path layers_dir = fs::path(args.out) / "layers";
  for (const std::string& name : m.layer_names())
    if (name.rfind("log_odds_", 0) != 0 && name != "elevation_scan")
      write_layer(layers_dir, name, m.unwrapped(m.layer(name)), m.size(), m.size(), m.resolution());
  write_elevation_comparison(layers_dir.string(), m.unwrapped(m.layer(grid::layer::kElevation)),
                             m.unwrapped(m.layer(grid::layer::kMerged)), m.size(), m.size(), m.resolution());

  json report;
  report["sylva_version"] = SYLVA_VERSION;
  report["input"] = args.input;
  report["frames"] = frames;
  report["poses"] = args.poses;
  report["semantics"] = args.semantics;
  report["timing_ms"] = {{"grid", stats_ms(t_grid)}, {"total", stats_ms(t_total)}};
  if (poses.odometry()) report["timing_ms"]["odometry"] = stats_ms(poses.odometry_ms());
  if (segmenter) {
    report["timing_ms"]["fusion"] = stats_ms(t_fusion);
    report["fusion"] = {{"input_points", fusion_total.input_points}, {"projected_points", fusion_total.projected_points}};
    if (fusion_total.agreement_points)
      report["fusion"]["label_agreement"] = double(agreement_num) / double(fusion_total.agreement_points);
  }
  report["hz"] = double(frames) / wall_s;
  report["grid"] = {{"resolution_m", config.resolution}, {"length_m", config.length}, {"robot_height_m", robot_height},
                    {"points", points}};
  if (truth) report["grid"].update(truth->finish(args.out, t_first, t_last));
  report["peak_rss_mb"] = peak_rss_mb();
  write_file_atomic((fs::path(args.out) / "report.json").string(), report.dump(2) + "\n");
  viz::write_report_html(args.out, report);

  std::printf("sylva grid: %zu frames (%s poses, %s semantics), grid %.1f ms/scan (p95 %.1f), %.1f Hz end to end\n", frames,
              args.poses.c_str(), args.semantics.c_str(), report["timing_ms"]["grid"]["mean"].get<double>(),
              report["timing_ms"]["grid"]["p95"].get<double>(), report["hz"].get<double>());
  if (truth) {
    const json& g = report["grid"];
    std::printf("  false obstacles %.2f %% (%.2f of %.2f m^2), obstacle recall %.4f (%zu cells), steep cells %zu -> %zu\n",
                g["false_obstacle_percent"].get<double>(), g["intersecting_obstacle_m2"].get<double>(),
                g["detected_obstacle_m2"].get<double>(), g["obstacle_recall"].get<double>(),
                g["true_obstacle_cells"].get<std::size_t>(), g["steep_cells_standard"].get<std::size_t>(),
                g["steep_cells_merged"].get<std::size_t>());
  }
  return 0;
}

}  // namespace sylva::app
