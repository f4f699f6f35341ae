#include "fuse_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "report_util.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/fusion/calibration.hpp"
#include "sylva/fusion/fusion.hpp"
#include "sylva/fusion/sequence_input.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/io/ply.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/map/scan_input.hpp"

namespace sylva::app {
namespace fs = std::filesystem;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

namespace {

double ms_since(clock_type::time_point t) { return std::chrono::duration<double, std::milli>(clock_type::now() - t).count(); }

fusion::SegmentationConfig segmentation_config(const FuseArgs& a) {
  fusion::SegmentationConfig c;
  c.backend = a.segmentation;
  c.class_map = a.class_map;
  c.dnn.model = a.model, c.dnn.model_config = a.model_config;
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(a.input_size);
  if (!(in >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0) throw Error("--input-size must be WxH, e.g. 512x512", a.input_size);
  c.dnn.input_width = w, c.dnn.input_height = h;
  return c;
}

std::array<double, 5> parse_distortion(const std::string& s) {
  std::array<double, 5> d = {0, 0, 0, 0, 0};
  std::istringstream in(s);
  std::string tok;
  std::size_t n = 0;
  while (std::getline(in, tok, ',')) {
    if (n == 5) throw Error("--distortion takes at most 5 values k1,k2,p1,p2,k3", s);
    try {
      d[n++] = std::stod(tok);
    } catch (const std::exception&) {
      throw Error("--distortion must be numbers k1,k2,p1,p2,k3", s);
    }
  }
  return d;
}

struct Totals {
  fusion::FusionStats sum;
  double agree = 0.0;
  std::map<int, std::size_t> hist;
  std::vector<double> t_fusion, t_segmentation;
  void add(const fusion::FusionStats& s, const PointCloud& fused) {
    sum.input_points += s.input_points, sum.in_fov += s.in_fov, sum.occluded += s.occluded;
    sum.low_confidence += s.low_confidence, sum.projected_points += s.projected_points;
    sum.agreement_points += s.agreement_points;
    if (s.label_agreement) agree += *s.label_agreement * double(s.agreement_points);
    for (auto l : fused.label)
      if (l) ++hist[l];
  }
};

json report(const FuseArgs& a, const Totals& t, std::size_t frames, double wall_s) {
  json hist = json::object();
  for (const auto& [c, n] : t.hist) hist[class_name(std::uint16_t(c))] = n;
  json r;
  r["sylva_version"] = SYLVA_VERSION;
  r["input"] = a.input;
  r["frames"] = frames;
  r["timing_ms"] = {{"fusion", stats_ms(t.t_fusion)}, {"segmentation", stats_ms(t.t_segmentation)}};
  r["hz"] = double(frames) / wall_s;
  r["fusion"] = {{"projected_points", t.sum.projected_points}, {"input_points", t.sum.input_points},
                 {"in_fov", t.sum.in_fov}, {"occluded", t.sum.occluded}, {"rejected", t.sum.low_confidence},
                 {"class_histogram", hist}, {"segmentation", a.segmentation}};
  if (t.sum.agreement_points > 0) r["fusion"]["label_agreement"] = t.agree / double(t.sum.agreement_points);
  r["peak_rss_mb"] = peak_rss_mb();
  return r;
}

void print_summary(const json& r) {
  const json& f = r["fusion"];
  std::printf("sylva fuse: %zu frame(s), %zu of %zu points projected (%zu in view, %zu occluded), fusion %.2f ms/frame\n",
              r["frames"].get<std::size_t>(), f["projected_points"].get<std::size_t>(),
              f["input_points"].get<std::size_t>(), f["in_fov"].get<std::size_t>(), f["occluded"].get<std::size_t>(),
              r["timing_ms"]["fusion"]["mean"].get<double>());
  std::printf("  classes:");
  for (const auto& [k, v] : f["class_histogram"].items()) std::printf(" %s %zu", k.c_str(), v.get<std::size_t>());
  std::printf("\n");
  if (f.contains("label_agreement"))
    std::printf("  label agreement with the point labels: %.4f\n", f["label_agreement"].get<double>());
}

int run_sequence(const FuseArgs& a, const fusion::FusionConfig& cfg) {
  const auto t_begin = clock_type::now();
  const io::SequenceMeta meta = io::read_sequence_meta(a.input);
  const std::vector<double> times = fusion::read_camera_times(a.input);
  std::function<SE3(double)> pose;
  io::Trajectory gt;
  if (fs::exists(fs::path(a.input) / "gt" / "poses_imu.tum")) {  // points at the image time (§IV-A)
    gt = io::read_tum((fs::path(a.input) / "gt" / "poses_imu.tum").string());
    pose = [&gt](double t) { return map::pose_at(gt.stamps, gt.poses, t); };
  }
  fusion::SegmentationConfig sc = segmentation_config(a);
  const auto segmenter = fusion::make_segmenter(sc);
  const std::size_t frames = std::min(times.size(), a.frames > 0 ? std::size_t(a.frames) : times.size());
  fs::create_directories(fs::path(a.out) / "fused");
  fs::create_directories(fs::path(a.out) / "overlay");
  Totals tot;
  std::size_t fused_frames = 0;
  std::vector<std::size_t> skipped;
  for (std::size_t k = 0; k < frames; ++k) {
    std::optional<fusion::SequenceFrame> loaded;
    try {
      loaded = fusion::load_sequence_frame(a.input, meta, int(k), times, pose);
    } catch (const Error& e) {  // a missing or damaged image: the robot keeps going (issue 12)
      std::fprintf(stderr, "sylva: warning: camera frame %zu skipped: %s\n", k, e.message().c_str());
      skipped.push_back(k);
      continue;
    }
    fusion::SequenceFrame& f = *loaded;
    ++fused_frames;
    auto t0 = clock_type::now();
    const fusion::Segmentation seg = segmenter->segment(f.images);
    tot.t_segmentation.push_back(ms_since(t0));
    fusion::FusionStats st;
    t0 = clock_type::now();
    const PointCloud fused = fusion::fuse(f.scan, f.T_camera_lidar, f.camera, seg, cfg, &st);
    tot.t_fusion.push_back(ms_since(t0));
    tot.add(st, fused);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu", k);
    io::write_ply((fs::path(a.out) / "fused" / (std::string(name) + ".ply")).string(), fused);
    io::write_png((fs::path(a.out) / "overlay" / (std::string(name) + ".png")).string(),
                  fusion::overlay(f.images.rgb, f.scan, f.T_camera_lidar, f.camera,
                                  a.overlay_colour == "range" ? fusion::OverlayColour::Range : fusion::OverlayColour::Class,
                                  &fused, 1));
    if (a.progress) std::fprintf(stderr, "\rfuse: frame %zu/%zu", k + 1, frames);
  }
  if (a.progress) std::fprintf(stderr, "\n");
  if (fused_frames == 0) throw Error("no camera frame could be read", a.input);
  json r = report(a, tot, fused_frames, std::chrono::duration<double>(clock_type::now() - t_begin).count());
  r["frames_skipped"] = {{"count", skipped.size()}, {"frames", skipped}};
  write_file_atomic((fs::path(a.out) / "report.json").string(), r.dump(2) + "\n");
  print_summary(r);
  return 0;
}

}  // namespace

int run_fuse(const FuseArgs& a) {
  fusion::FusionConfig cfg;
  if (!a.config.empty()) cfg = load_config<fusion::FusionConfig>(a.config);
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw Error("cannot create output directory: " + ec.message(), a.out);
  if (io::detect_kind(a.input) == io::FileKind::SylvaSequence) {
    FuseArgs s = a;
    if (a.labels.empty() && a.segmentation == "files") s.segmentation = "ground-truth";  // the simulator's
    return run_sequence(s, cfg);
  }
  const auto t_begin = clock_type::now();
  if (a.image.empty()) throw Error("fuse needs --image for a single scan");
  if (a.intrinsics.empty() || a.extrinsic.empty()) throw Error("fuse needs --intrinsics and --extrinsic for a single scan");
  PointCloud scan = io::read_cloud(a.input).cloud;
  fusion::CameraFrame images;
  images.rgb = fusion::read_image(a.image);
  fusion::CameraModel cam = fusion::read_intrinsics(a.intrinsics);
  if (!a.distortion.empty()) cam.distortion = parse_distortion(a.distortion);
  if (cam.width == 0 && cam.height == 0) cam.width = images.rgb.width, cam.height = images.rgb.height;
  SE3 T = fusion::read_transform(a.extrinsic);
  if (a.invert_extrinsic) T = T.inverse();
  if (!a.labels.empty()) {
    const io::Image8 l = fusion::read_image(a.labels, true);
    (a.segmentation == "ground-truth" ? images.label_image : images.class_image) = l;
  } else if (a.segmentation != "opencv-dnn") {
    throw Error("--segmentation " + a.segmentation + " needs --labels (the class image)");
  }
  if (!a.confidence.empty()) images.confidence_image = fusion::read_image(a.confidence, true);
  const auto segmenter = fusion::make_segmenter(segmentation_config(a));
  Totals tot;
  auto t0 = clock_type::now();
  const fusion::Segmentation seg = segmenter->segment(images);
  tot.t_segmentation.push_back(ms_since(t0));
  // No-returns stored as zeros (KITTI .bin of an Ouster, e.g. RELLIS-3D) are not points: they
  // keep label 0 and confidence 0 but stay in the output so that it matches the input order.
  fusion::FusionStats st;
  t0 = clock_type::now();
  PointCloud fused = fusion::fuse(scan, T, cam, seg, cfg, &st);
  tot.t_fusion.push_back(ms_since(t0));
  tot.add(st, fused);
  io::write_ply((fs::path(a.out) / "fused.ply").string(), fused);
  io::write_png((fs::path(a.out) / "overlay.png").string(),
                fusion::overlay(images.rgb, scan, T, cam,
                                a.overlay_colour == "range" ? fusion::OverlayColour::Range : fusion::OverlayColour::Class,
                                &fused, std::max(1, cam.width / 640)));
  const json r = report(a, tot, 1, std::chrono::duration<double>(clock_type::now() - t_begin).count());
  write_file_atomic((fs::path(a.out) / "report.json").string(), r.dump(2) + "\n");
  print_summary(r);
  return 0;
}

}  // namespace sylva::app
