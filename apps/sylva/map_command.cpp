#include "map_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "report_util.hpp"
#include "scan_poses.hpp"
#include "voxel_votes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/viz/figures.hpp"
#include "sylva/viz/report_html.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/scan_input.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/odometry/odometry.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

int run_map(const MapArgs& args) {
  using clock = std::chrono::steady_clock;
  const auto t_begin = clock::now();
  if (io::detect_kind(args.input) != io::FileKind::SylvaSequence)
    throw Error("map reads a sylva sequence directory", args.input);
  const io::SequenceMeta meta = io::read_sequence_meta(args.input);
  map::MapConfig config;
  if (!args.config.empty()) config = load_config<map::MapConfig>(args.config);
  const double min_range = std::max(config.min_range, meta.lidar.min_range);
  const SE3 T_base_lidar = io::from_pose_array(meta.lidar.T_base_lidar);
  const std::size_t frames =
      args.frames > 0 ? std::min<std::size_t>(std::size_t(args.frames), std::size_t(meta.frames)) : std::size_t(meta.frames);
  if (frames == 0) throw Error("the sequence holds no scans", args.input);

  // Poses: a trajectory (ground truth at the IMU rate, or a file) or sylva's odometry per scan.
  ScanPoses poses(args.input, meta, args.poses);
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), args.out);

  map::VdbMap vdb(config);
  VoxelLabelVotes votes;
  std::vector<double> t_mapping, t_total;
  std::size_t points = 0, labelled_scans = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    const auto t0 = clock::now();
    PointCloud scan = io::read_sequence_scan(args.input, int(k)).cloud;
    remove_non_finite(scan);
    const auto [T_start, T_end] = poses.next(scan);
    const map::WorldScan w = map::world_scan(scan, T_base_lidar, T_start, T_end, min_range);
    // Ground-truth scores as the per-point input until the network (D4.4 §3) provides them.
    const std::vector<float> logits = map::logits_from_labels(w.labels, config.score_clamp);
    labelled_scans += w.labels.empty() ? 0 : 1;
    const auto t1 = clock::now();
    vdb.integrate(w.points, w.origin, logits);
    const auto t2 = clock::now();
    t_mapping.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    t_total.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    points += w.points.size();
    votes.add(vdb, w.points, w.labels, w.origin, config.max_range);
    if (args.progress) std::fprintf(stderr, "\rmap: frame %zu/%zu", k + 1, frames);
  }
  if (args.progress) std::fprintf(stderr, "\n");

  // Voxel traversability accuracy: occupied voxels with fused scores, thresholded at p > 0.5
  // (§4.1), against the majority of the labelled points that fell into them.
  const std::vector<map::OccupiedVoxel> occupied = vdb.occupied_voxels();
  const VoxelAccuracy acc = votes.evaluate(vdb, occupied);
  const std::size_t evaluated = acc.evaluated, traversable = acc.traversable;
  vdb.save((fs::path(args.out) / "map.vdb").string());
  io::write_ply((fs::path(args.out) / "map.ply").string(), map::classified_cloud(vdb));
  viz::write_map_figures(args.out, occupied, config.voxel_size, {}, std::nullopt);  // figures/ (issue 11)
  const double wall_s = std::chrono::duration<double>(clock::now() - t_begin).count();

  json report;
  report["sylva_version"] = SYLVA_VERSION;
  report["input"] = args.input;
  report["frames"] = frames;
  report["poses"] = args.poses;
  report["timing_ms"] = {{"mapping", stats_ms(t_mapping)}, {"total", stats_ms(t_total)}};
  if (poses.odometry()) report["timing_ms"]["odometry"] = stats_ms(poses.odometry_ms());
  report["hz"] = double(frames) / wall_s;
  report["map"] = {{"voxels_occupied", occupied.size()},
                   {"voxels_known", vdb.num_known()},
                   {"voxels_traversable", traversable},
                   {"memory_mb", vdb.memory_mb()},
                   {"voxel_size_m", config.voxel_size},
                   {"max_range_m", config.max_range},
                   {"points", points}};
  if (labelled_scans > 0) {
    report["map"]["voxel_traversability_accuracy"] = acc.accuracy();
    report["map"]["voxels_evaluated"] = evaluated;
    report["map"]["traversability_input"] = "ground-truth class scores";
  }
  report["peak_rss_mb"] = peak_rss_mb();
  write_file_atomic((fs::path(args.out) / "report.json").string(), report.dump(2) + "\n");
  viz::write_report_html(args.out, report);

  std::printf("sylva map: %zu frames (%s poses), mapping %.1f ms/scan (p95 %.1f), %zu occupied of %zu known voxels, %.1f MB\n",
              frames, args.poses.c_str(), report["timing_ms"]["mapping"]["mean"].get<double>(),
              report["timing_ms"]["mapping"]["p95"].get<double>(), occupied.size(), vdb.num_known(), vdb.memory_mb());
  if (report["map"].contains("voxel_traversability_accuracy"))
    std::printf("  voxel traversability accuracy %.4f over %zu voxels (ground-truth scores as input)\n",
                report["map"]["voxel_traversability_accuracy"].get<double>(), evaluated);
  return 0;
}

}  // namespace sylva::app
