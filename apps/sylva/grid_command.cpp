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

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

// A float32 or uint8 2-D .npy (NumPy v1.0, C order) as floats; throws sylva::Error naming the file.
std::vector<float> read_npy_2d(const std::string& path, int rows, int cols) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open", path);
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw Error("not a .npy file", path);
  unsigned char len[2];
  f.read(reinterpret_cast<char*>(len), 2);
  std::string header(std::size_t(len[0] | (len[1] << 8)), '\0');
  f.read(header.data(), std::streamsize(header.size()));
  const bool f4 = header.find("'<f4'") != std::string::npos, u1 = header.find("'|u1'") != std::string::npos;
  if (!f || (!f4 && !u1) || header.find("'fortran_order': False") == std::string::npos)
    throw Error("unsupported .npy layout (float32 or uint8, C order)", path);
  const std::size_t n = std::size_t(rows) * std::size_t(cols);
  std::vector<float> out(n);
  if (f4) {
    f.read(reinterpret_cast<char*>(out.data()), std::streamsize(n * 4));
  } else {
    std::vector<std::uint8_t> b(n);
    f.read(reinterpret_cast<char*>(b.data()), std::streamsize(n));
    for (std::size_t i = 0; i < n; ++i) out[i] = b[i];
  }
  if (!f) throw Error("truncated .npy raster (expected " + std::to_string(rows) + "x" + std::to_string(cols) + ")", path);
  return out;
}

// gt/footprint.csv: t,x,y,z,yaw -> (x, y, yaw) for t in [t0, t1].
std::vector<Eigen::Vector3d> read_footprint(const std::string& path, double t0, double t1) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open", path);
  std::string line;
  std::getline(f, line);
  std::vector<Eigen::Vector3d> out;
  while (std::getline(f, line)) {
    double t, x, y, z, yaw;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &x, &y, &z, &yaw) != 5) throw Error("bad footprint line", path);
    if (t >= t0 - 1e-6 && t <= t1 + 1e-6) out.emplace_back(x, y, yaw);
  }
  return out;
}

// Rows flipped so that +y is up in the image.
io::Image8 gray(const std::vector<float>& v, int rows, int cols, float lo, float hi) {
  io::Image8 im{cols, rows, 3, std::vector<std::uint8_t>(std::size_t(rows) * cols * 3, 0)};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float x = v[std::size_t(r) * cols + c];
      std::uint8_t* px = &im.data[(std::size_t(rows - 1 - r) * cols + c) * 3];
      if (std::isnan(x)) {
        px[0] = 40, px[1] = 0, px[2] = 40;  // unknown
        continue;
      }
      const float a = hi > lo ? std::clamp((x - lo) / (hi - lo), 0.f, 1.f) : 0.f;
      px[0] = px[1] = px[2] = std::uint8_t(std::lround(255 * a));
    }
  return im;
}

io::Image8 classes(const std::vector<float>& v, int rows, int cols) {
  static const std::uint8_t pal[kNumClasses][3] = {{0, 0, 0},     {140, 110, 80}, {120, 200, 60}, {40, 120, 40},
                                                   {150, 60, 20}, {20, 80, 20},   {130, 130, 130}, {200, 160, 40},
                                                   {230, 30, 200}, {120, 180, 255}};
  io::Image8 im{cols, rows, 3, std::vector<std::uint8_t>(std::size_t(rows) * cols * 3, 0)};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float x = v[std::size_t(r) * cols + c];
      if (std::isnan(x) || x < 0 || x >= kNumClasses) continue;
      std::memcpy(&im.data[(std::size_t(rows - 1 - r) * cols + c) * 3], pal[int(x)], 3);
    }
  return im;
}

void write_layer(const fs::path& dir, const std::string& name, const std::vector<float>& v, int rows, int cols) {
  io::write_npy((dir / (name + ".npy")).string(), v, rows, cols);
  io::Image8 im;
  if (name.find("class") != std::string::npos) {
    im = classes(v, rows, cols);
  } else if (name.find("slope") != std::string::npos) {
    im = gray(v, rows, cols, 0.f, float(M_PI / 2));
  } else if (name == grid::layer::kObstacle || name == grid::layer::kSky) {
    im = gray(v, rows, cols, 0.f, 1.f);
  } else {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (float x : v)
      if (!std::isnan(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    im = gray(v, rows, cols, lo, hi);
  }
  io::write_png((dir / (name + ".png")).string(), im);
}

// ON Fig. 7 colours: traversed blue, detected obstacles red, their intersection purple, other
// observed cells grey; true rigid obstacles missed in yellow.
io::Image8 evaluation_image(const grid::Raster& r, const std::vector<std::uint8_t>& observed,
                            const std::vector<float>& obstacle, const std::vector<std::uint8_t>& traversed,
                            const std::vector<std::uint8_t>& rigid) {
  io::Image8 im{r.cols, r.rows, 3, std::vector<std::uint8_t>(r.cells() * 3, 0)};
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const std::size_t k = std::size_t(row) * r.cols + col;
      std::uint8_t* px = &im.data[(std::size_t(r.rows - 1 - row) * r.cols + col) * 3];
      const bool o = obstacle[k] == 1.f;
      std::uint8_t rgb[3] = {0, 0, 0};
      if (observed[k]) rgb[0] = rgb[1] = rgb[2] = 90;
      if (traversed[k]) rgb[0] = 40, rgb[1] = 80, rgb[2] = 255;
      if (o) rgb[0] = 255, rgb[1] = 30, rgb[2] = 30;
      if (o && traversed[k]) rgb[0] = 200, rgb[1] = 40, rgb[2] = 255;
      if (rigid[k] && !o) rgb[0] = 255, rgb[1] = 230, rgb[2] = 0;
      std::memcpy(px, rgb, 3);
    }
  return im;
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
  const fs::path gt_dir = fs::path(args.input) / "gt";
  const bool have_truth = gt && fs::exists(gt_dir / "elevation.npy") && fs::exists(gt_dir / "traversable.npy") &&
                          fs::exists(gt_dir / "footprint.csv") && meta.raster.rows > 0 && meta.raster.cols > 0;
  grid::Raster raster{meta.raster.origin_x, meta.raster.origin_y, meta.raster.resolution, meta.raster.rows, meta.raster.cols};
  std::vector<float> gt_elevation, gt_traversable;
  if (have_truth) {
    gt_elevation = read_npy_2d((gt_dir / "elevation.npy").string(), raster.rows, raster.cols);
    gt_traversable = read_npy_2d((gt_dir / "traversable.npy").string(), raster.rows, raster.cols);
  }
  std::error_code ec;
  fs::create_directories(fs::path(args.out) / "layers", ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), args.out);

  grid::SemanticGrid sgrid(config, robot_height);
  const std::vector<std::string> recorded = {grid::layer::kObstacle, grid::layer::kSky, grid::layer::kElevation,
                                             grid::layer::kMerged, grid::layer::kGround, grid::layer::kSlopeElevation,
                                             grid::layer::kSlopeMerged, grid::layer::kGroundClass,
                                             grid::layer::kObstacleClass};
  std::optional<grid::GridRecorder> recorder;
  if (have_truth) recorder.emplace(raster, recorded);
  std::vector<std::uint8_t> rigid_truth(have_truth ? raster.cells() : 0, 0);
  auto rigid_class = [](std::uint16_t l) {
    return l == id(SemanticClass::Stem) || l == id(SemanticClass::Rock) || l == id(SemanticClass::Deadwood);
  };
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
    if (recorder) {
      recorder->record(sgrid);
      // Truth: labelled points of rigid classes within robot height above the bare earth, moved
      // with the ground-truth poses, in cells the simulator's raster marks non-traversable.
      const map::WorldScan* truth = &w;
      map::WorldScan w_gt;
      if (args.poses != "gt" && !w.labels.empty()) {
        w_gt = map::world_scan(scan, T_base_lidar, map::pose_at(gt->stamps, gt->poses, ts),
                               map::pose_at(gt->stamps, gt->poses, te), config.min_range);
        truth = &w_gt;
      }
      for (std::size_t i = 0; i < truth->labels.size(); ++i) {
        if (!rigid_class(truth->labels[i])) continue;
        const Eigen::Vector3d& p = truth->points[i];
        if ((p - truth->origin).norm() > config.max_range) continue;
        const long c = raster.index(p.x(), p.y());
        if (c < 0 || gt_traversable[std::size_t(c)] != 0.f) continue;
        const double h = p.z() - gt_elevation[std::size_t(c)];
        if (h > 0.0 && h < robot_height) rigid_truth[std::size_t(c)] = 1;
      }
    }
    if (args.progress) std::fprintf(stderr, "\rgrid: frame %zu/%zu", k + 1, frames);
  }
  if (args.progress) std::fprintf(stderr, "\n");
  const double wall_s = std::chrono::duration<double>(clock_type::now() - t_begin).count();

  // Final window layers.
  const grid::GridMap& m = sgrid.map();
  const fs::path layers_dir = fs::path(args.out) / "layers";
  for (const std::string& name : m.layer_names())
    if (name.rfind("log_odds_", 0) != 0 && name != "elevation_scan") write_layer(layers_dir, name, m.unwrapped(m.layer(name)), m.size(), m.size());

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
  if (recorder) {
    const fs::path map_dir = fs::path(args.out) / "map";
    fs::create_directories(map_dir, ec);
    for (const std::string& name : recorded) write_layer(map_dir, name, recorder->layer(name), raster.rows, raster.cols);
    const std::vector<std::uint8_t> traversed =
        grid::footprint_mask(raster, read_footprint((gt_dir / "footprint.csv").string(), t_first, t_last),
                             meta.footprint_length_m, meta.footprint_width_m);
    const grid::GridMetrics g = grid::evaluate_grid(
        raster, recorder->observed(), recorder->layer(grid::layer::kObstacle), recorder->layer(grid::layer::kSlopeElevation),
        recorder->layer(grid::layer::kSlopeMerged), traversed, rigid_truth, config.slope_threshold_deg);
    std::vector<float> truth_f(rigid_truth.begin(), rigid_truth.end()), traversed_f(traversed.begin(), traversed.end());
    io::write_npy((map_dir / "true_obstacle.npy").string(), truth_f, raster.rows, raster.cols);
    io::write_npy((map_dir / "traversed.npy").string(), traversed_f, raster.rows, raster.cols);
    io::write_png((map_dir / "evaluation.png").string(),
                  evaluation_image(raster, recorder->observed(), recorder->layer(grid::layer::kObstacle), traversed, rigid_truth));
    report["grid"].update({{"false_obstacle_percent", g.false_obstacle_percent},
                           {"obstacle_recall", g.obstacle_recall},
                           {"steep_cells_standard", g.steep_cells_standard},
                           {"steep_cells_merged", g.steep_cells_merged},
                           {"detected_obstacle_m2", g.detected_obstacle_m2},
                           {"intersecting_obstacle_m2", g.intersecting_obstacle_m2},
                           {"traversed_m2", g.traversed_m2},
                           {"observed_m2", double(g.observed_cells) * raster.resolution * raster.resolution},
                           {"true_obstacle_cells", g.true_obstacle_cells},
                           {"detected_true_obstacle_cells", g.detected_true_obstacle_cells},
                           {"slope_threshold_deg", config.slope_threshold_deg}});
  }
  report["peak_rss_mb"] = peak_rss_mb();
  write_file_atomic((fs::path(args.out) / "report.json").string(), report.dump(2) + "\n");

  std::printf("sylva grid: %zu frames (%s poses, %s semantics), grid %.1f ms/scan (p95 %.1f), %.1f Hz end to end\n", frames,
              args.poses.c_str(), args.semantics.c_str(), report["timing_ms"]["grid"]["mean"].get<double>(),
              report["timing_ms"]["grid"]["p95"].get<double>(), report["hz"].get<double>());
  if (recorder) {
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
