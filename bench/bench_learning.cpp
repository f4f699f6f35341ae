// Traversability network inference per scan (issue 5 targets: <= 50 ms per OS1-64 scan on 2 cores,
// peak memory < 1.5 GB), by phase, on a simulated OS1-64 scan, the real RELLIS-3D OS1-64 scan and
// the 3 labelled KITTI scans (with per-class IoU against SemanticKITTI, mapped by data/classes/semantickitti.yaml).
//   build/bench/sylva_bench_learning [MODEL] [REPS] [THREADS]   (THREADS 0: TBB's default, all cores)
// Prints a Markdown table for docs/RESULTS.md; wall and process CPU time per phase.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "sylva/core/class_map.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/kitti.hpp"
#include "sylva/learning/classifier.hpp"
#include "sylva/learning/labels.hpp"
#include "sylva/eval/classification_metrics.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva/sim/trajectory.hpp"

using namespace sylva;
namespace fs = std::filesystem;

namespace {

const std::string kData = SYLVA_SHARED_DATA;

double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

PointCloud simulated_os1_64() {
  const sim::Preset p = sim::preset("ugv-trail");
  const sim::World world = sim::generate_world(p.world);
  sim::Scene scene(world);
  const auto traj = sim::PlatformTrajectory::plan(world, p.platform, p.trajectory, 10.0, 1);
  scene.set_time(3.0);
  return sim::simulate_scan(scene, sim::lidar_model("os1-64"),
                            [&](double t) { return traj.at(t).pose * p.T_base_lidar; }, 3.0, 1);
}

// Real scans carry no-return points at the origin (../shared/data/README.md): drop them.
PointCloud returns_only(const PointCloud& c) {
  std::vector<bool> keep(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) keep[i] = c.xyz[i].norm() > 1e-3;
  return select(c, keep);
}

struct Row {
  std::string name;
  std::size_t points = 0;
  int voxels = 0;
  double vox = 0, maps = 0, net = 0, scores = 0, total = 0, min_total = 1e9, cpu = 0;
};

Row time_scan(const learning::Classifier& clf, const std::string& name, const PointCloud& scan, int reps) {
  Row r;
  r.name = name;
  r.points = scan.size();
  clf.classify(scan);  // warm-up: first-touch page faults, lazy init
  const double c0 = cpu_s();
  for (int k = 0; k < reps; ++k) {
    const learning::Classification c = clf.classify(scan);
    r.voxels = c.voxels;
    r.vox += c.voxelize_ms / reps, r.maps += c.maps_ms / reps, r.net += c.network_ms / reps;
    r.scores += c.scores_ms / reps, r.total += c.total_ms / reps;
    r.min_total = std::min(r.min_total, c.total_ms);
  }
  r.cpu = 1e3 * (cpu_s() - c0) / reps;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string model = argc > 1 ? argv[1] : std::string(SYLVA_SOURCE_DIR) + "/models/traversability.pt";
    const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
    const int threads = argc > 3 ? std::atoi(argv[3]) : 0;
    std::optional<tbb::global_control> limit;
    if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
    const learning::Classifier clf = learning::Classifier::load(model);
    std::vector<Row> rows;
    rows.push_back(time_scan(clf, "simulated OS1-64 (ugv-trail)", simulated_os1_64(), reps));
    const std::string rellis = kData + "/rellis3d/000104.bin";
    if (fs::exists(rellis))
      rows.push_back(time_scan(clf, "RELLIS-3D OS1-64 000104", returns_only(io::read_kitti_bin(rellis).cloud), reps));
    else
      std::printf("note: %s absent, RELLIS row skipped\n", rellis.c_str());

    eval::ClassificationMetrics kitti;
    int kitti_scans = 0;
    for (int f = 0; f < 3; ++f) {
      char stem[16];
      std::snprintf(stem, sizeof stem, "%06d", f);
      const std::string bin = kData + "/kitti00/velodyne/" + stem + ".bin",
                        lab = kData + "/kitti00/labels/" + stem + ".label";
      if (!fs::exists(bin) || !fs::exists(lab)) continue;
      const PointCloud scan = io::read_semantic_kitti(bin, lab).cloud;
      rows.push_back(time_scan(clf, std::string("KITTI 00 ") + stem + " (HDL-64)", scan, std::max(1, reps / 4)));
      const learning::Classification c = clf.classify(scan);
      // SemanticKITTI -> sylva classes by data/classes/semantickitti.yaml, as the KITTI source of
      // `sylva classify ../shared/data/kitti00` (one rule), then the 4 classes and targets.
      const ClassMap& to_sylva = builtin_class_map("semantickitti");
      std::vector<std::uint8_t> truth(scan.size(), learning::kIgnore);
      std::vector<float> target(scan.size(), std::nanf(""));
      for (std::size_t i = 0; i < scan.size(); ++i) {
        if (!std::isfinite(c.score[i])) continue;  // outside the range gate
        const std::uint16_t cls = to_sylva(scan.label[i]);
        truth[i] = learning::label4_from_sylva(cls);
        if (const auto t = traversability_target(cls)) target[i] = *t;
      }
      kitti.add_labels(truth, c.label);
      kitti.add_traversability(target, c.score);
      ++kitti_scans;
    }

    std::printf("| scan | points | voxels | voxelise | kernel maps | network | scores | total mean (min) | CPU |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows)
      std::printf("| %s | %zu | %d | %.1f | %.1f | %.1f | %.1f | **%.1f** (%.1f) | %.1f |\n", r.name.c_str(), r.points,
                  r.voxels, r.vox, r.maps, r.net, r.scores, r.total, r.min_total, r.cpu);
    std::printf("ms per scan, mean of %d runs (KITTI %d) after one warm-up; CPU = process CPU time per scan.\n", reps,
                std::max(1, reps / 4));
    std::printf("threads %s, peak RSS %.0f MB\n", threads > 0 ? std::to_string(threads).c_str() : "all", peak_rss_mb());
    if (kitti_scans > 0) {
      std::printf("KITTI 00 frames 0-%d, per point (ground / shrub / stem / canopy IoU, mIoU):", kitti_scans - 1);
      for (int c = 0; c < 4; ++c) std::printf(" %.1f", kitti.iou(c));
      std::printf(" / mIoU %.1f; traversability accuracy %.1f %%, non-traversable recall %.1f %%\n", kitti.miou(),
                  kitti.traversability_accuracy(), kitti.non_traversable_recall());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_bench_learning: error: %s\n", e.what());
    return 1;
  }
}
