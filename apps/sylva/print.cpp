#include "print.hpp"

#include <cstdio>

namespace sylva::app {
using nlohmann::json;
using pipeline::Command;

namespace {

double mean_ms(const json& r, const char* stage) {
  return r["timing_ms"].contains(stage) ? r["timing_ms"][stage].value("mean", 0.0) : 0.0;
}

void print_odometry_metrics(const json& r) {
  if (!r.contains("odometry")) return;
  const json& o = r["odometry"];
  if (o.contains("ate_rmse_m"))
    std::printf("  ATE %.3f m (SE(3) aligned), RPE %.2f %% over %.1f m\n", o["ate_rmse_m"].get<double>(),
                o["rpe_percent"].get<double>(), o["path_length_m"].get<double>());
  if (o.value("degenerate_frames", 0) > 0)
    std::printf("  %d degenerate frames (frames.csv: degenerate; docs/formats.md)\n", o["degenerate_frames"].get<int>());
}

void print_grid_metrics(const json& r) {
  if (!r.contains("grid") || !r["grid"].contains("obstacle_recall")) return;
  const json& g = r["grid"];
  std::printf("  grid: false obstacles %.2f %% (%.2f of %.2f m^2), obstacle recall %.4f (%zu cells), steep cells %zu -> %zu\n",
              g["false_obstacle_percent"].get<double>(), g["intersecting_obstacle_m2"].get<double>(),
              g["detected_obstacle_m2"].get<double>(), g["obstacle_recall"].get<double>(),
              g["true_obstacle_cells"].get<std::size_t>(), g["steep_cells_standard"].get<std::size_t>(),
              g["steep_cells_merged"].get<std::size_t>());
}

void print_map_metrics(const json& r) {
  if (!r.contains("map")) return;
  const json& m = r["map"];
  std::printf("  map: %zu occupied of %zu known voxels, %.1f MB", m["voxels_occupied"].get<std::size_t>(),
              m["voxels_known"].get<std::size_t>(), m["memory_mb"].get<double>());
  if (m.contains("voxel_traversability_accuracy"))
    std::printf(", voxel traversability accuracy %.4f over %zu voxels (%s)", m["voxel_traversability_accuracy"].get<double>(),
                m["voxels_evaluated"].get<std::size_t>(), m["traversability_input"].get<std::string>().c_str());
  std::printf("\n");
}

void print_fusion(const json& r) {
  if (!r.contains("fusion")) return;
  const json& f = r["fusion"];
  std::printf("  fusion: %zu of %zu points projected (%zu in view, %zu occluded), %.2f ms/frame\n",
              f["projected_points"].get<std::size_t>(), f["input_points"].get<std::size_t>(), f["in_fov"].get<std::size_t>(),
              f["occluded"].get<std::size_t>(), mean_ms(r, "fusion"));
  std::printf("  classes:");
  for (const auto& [k, v] : f["class_histogram"].items()) std::printf(" %s %zu", k.c_str(), v.get<std::size_t>());
  std::printf("\n");
  if (f.contains("label_agreement")) std::printf("  label agreement with the point labels: %.4f\n", f["label_agreement"].get<double>());
}

void print_classification(const json& r) {
  if (!r.contains("classification")) return;
  const json& c = r["classification"];
  const auto num = [](const json& v) { return v.is_number() ? v.get<double>() : 0.0 / 0.0; };
  std::printf("  classification: mIoU %.1f, traversability accuracy %.1f %%\n", num(c["miou"]), num(c["traversability_accuracy"]));
}

}  // namespace

void print_summary(Command command, const json& r, const std::string& out) {
  const std::size_t frames = r["frames"].get<std::size_t>();
  const char* interrupted = r.value("interrupted", false) ? " (interrupted)" : "";
  const double hz = r["hz"].get<double>();
  if (command == Command::Odometry) {
    std::printf("sylva odometry: %zu frames%s, %.1f Hz end to end, odometry %.1f ms/frame (p95 %.1f)%s\n", frames, interrupted,
                hz, mean_ms(r, "odometry"), r["timing_ms"]["odometry"].value("p95", 0.0),
                r["imu"].value("used", false) ? " with IMU" : " LiDAR only");
  } else if (command == Command::Classify) {
    std::printf("sylva classify: %zu scans%s, %.1f ms/scan -> %s\n", frames, interrupted, mean_ms(r, "classification"), out.c_str());
  } else if (command == Command::Fuse) {
    std::printf("sylva fuse: %zu frame(s)%s -> %s\n", frames, interrupted, out.c_str());
  } else if (command == Command::Map) {
    std::printf("sylva map: %zu frames%s (%s poses), mapping %.1f ms/scan (p95 %.1f), %.1f Hz end to end\n", frames, interrupted,
                r["poses"].get<std::string>().c_str(), mean_ms(r, "mapping"), r["timing_ms"]["mapping"].value("p95", 0.0), hz);
  } else if (command == Command::Grid) {
    std::printf("sylva grid: %zu frames%s (%s poses, %s semantics), grid %.1f ms/scan (p95 %.1f), %.1f Hz end to end\n", frames,
                interrupted, r["poses"].get<std::string>().c_str(), r["semantics"].get<std::string>().c_str(),
                mean_ms(r, "grid"), r["timing_ms"]["grid"].value("p95", 0.0), hz);
  } else {
    std::printf("sylva run: %zu frames%s, %.1f Hz end to end (ms/frame: odometry %.1f, fusion %.1f, classification %.1f, "
                "mapping %.1f, grid %.1f), %.0f MB peak\n",
                frames, interrupted, hz, mean_ms(r, "odometry"), mean_ms(r, "fusion") + mean_ms(r, "segmentation"),
                mean_ms(r, "classification"), mean_ms(r, "mapping"), mean_ms(r, "grid"), r["peak_rss_mb"].get<double>());
  }
  print_odometry_metrics(r);
  print_classification(r);
  print_fusion(r);
  print_map_metrics(r);
  print_grid_metrics(r);
  std::printf("  outputs: %s/ (report.json)\n", out.c_str());
}

void print_label_transfer(const json& r, const std::string& out) {
  const json& t = r["label_transfer"];
  std::printf("sylva label-transfer: %zu scans, %.1f %% of points labelled", r["scans"].get<std::size_t>(),
              t["coverage"].is_number() ? 100.0 * t["coverage"].get<double>() : 0.0);
  if (t["agreement"].is_number()) std::printf(", %.2f %% agree with the scans' labels", 100.0 * t["agreement"].get<double>());
  std::printf(" -> %s\n", out.c_str());
}

}  // namespace sylva::app
