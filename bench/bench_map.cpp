// sylva's VDB map against OctoMap (issue 6): the same simulated OS1-64 scans (ugv-trail), the
// same ground-truth poses and points, 0.1 m, 30 m max range, OctoMap's log-odds parameters.
// Prints per-scan integration times, map memory, each instruction-set path's time (issue 22),
// the agreement of voxel states and, last,
//   vdb_vs_octomap speedup=<octomap / sylva> agreement=<fraction> sylva_ms=<per scan> octomap_ms=<per scan>
//
//   sylva_bench_map [--frames N] [--skip K] [--seq DIR] [--threads T] [--sylva-only] [--simd PATH] [--reps R]
// --simd scalar|avx2|avx512: the path of the main run and the OctoMap comparison (default: as
// SYLVA_SIMD, else the fastest the CPU runs). Every path the CPU runs is then timed R times
// (default 3), interleaved so that a change in the machine's other load hits all paths alike:
//   map_simd <path>_ms=<median ms/scan, all threads> ... avx2_vs_avx512=<ratio> identical=<0|1>
// Without --seq it simulates `ugv-trail --frames K+N --seed 1` into the temp directory once.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <octomap/OcTree.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "sylva/core/allocator.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/core/classes.hpp"
#include "sylva/map/traversability.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva/sim/sequence.hpp"

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

namespace {

double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

double cpu_ms() {  // this process, all threads
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}

enum State { Unknown, Free, Occupied };

// Of the voxels either map knows, the fraction in the same state (occupied/free/unknown).
struct Agreement {
  std::size_t same = 0, differ = 0, sylva_only = 0, octomap_only = 0;
  double fraction() const { return double(same) / double(std::max<std::size_t>(1, same + differ)); }
};

Agreement compare(const sylva::map::VdbMap& map, const octomap::OcTree& tree) {
  Agreement a;
  constexpr int kOff = 32768;  // OctoMap keys are ours + 2^15
  map.for_each_known([&](const Eigen::Vector3i& k, std::int16_t l) {
    const octomap::OcTreeNode* n =
        tree.search(octomap::OcTreeKey(std::uint16_t(k.x() + kOff), std::uint16_t(k.y() + kOff), std::uint16_t(k.z() + kOff)));
    const State mine = l > 0 ? Occupied : Free;
    const State theirs = !n ? Unknown : tree.isNodeOccupied(n) ? Occupied : Free;
    if (mine == theirs) ++a.same;
    else ++a.differ, a.sylva_only += theirs == Unknown;
  });
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getIndexKey();
    const int size = 1 << (tree.getTreeDepth() - it.getDepth());  // pruned leaves cover size^3 voxels
    for (int x = 0; x < size; ++x)
      for (int y = 0; y < size; ++y)
        for (int z = 0; z < size; ++z) {
          const Eigen::Vector3i key(int(k[0]) + x - kOff, int(k[1]) + y - kOff, int(k[2]) + z - kOff);
          if (!map.occupancy_logodds_fixed(key)) ++a.differ, ++a.octomap_only;
        }
  }
  return a;
}

struct Scans {
  std::vector<sylva::odometry::WorldScan> scans;
  std::vector<std::vector<float>> logits;
  std::size_t points = 0;
};

// Scans skip .. skip + frames - 1 in the world frame with ground-truth poses and class scores.
Scans load_scans(const std::string& seq, int skip, int frames, const sylva::map::MapConfig& config) {
  const sylva::io::SequenceMeta meta = sylva::io::read_sequence_meta(seq);
  const sylva::io::Trajectory gt = sylva::io::read_tum((fs::path(seq) / "gt" / "poses_imu.tum").string());
  const sylva::SE3 T_bl = sylva::io::from_pose_array(meta.lidar.T_base_lidar);
  Scans out;
  for (int k = skip; k < skip + frames; ++k) {
    const sylva::PointCloud scan = sylva::io::read_sequence_scan(seq, k).cloud;
    const auto [t0, t1] = sylva::scan_time_span(scan);
    sylva::odometry::WorldScan w = sylva::odometry::world_scan(scan, T_bl, sylva::io::pose_at(gt, t0),
                                                     sylva::io::pose_at(gt, t1), meta.lidar.min_range);
    // Both maps get the very same float coordinates (OctoMap's point3d is float).
    for (auto& p : w.points) p = p.cast<float>().cast<double>();
    w.origin = w.origin.cast<float>().cast<double>();
    out.points += w.points.size();
    std::vector<float> scores(w.labels.size(), std::nanf(""));
    for (std::size_t i = 0; i < w.labels.size(); ++i)
      if (const auto t = sylva::traversability_target(w.labels[i])) scores[i] = *t;
    out.logits.push_back(sylva::map::score_logits(scores, config.score_clamp));
    out.scans.push_back(std::move(w));
  }
  return out;
}

struct Run {
  std::vector<double> ms;            // per scan, wall
  sylva::map::IntegrationStats sum;  // per-scan means of the phases and counts
  double cpu = 0;                    // ms per scan, all threads of the process
};

sylva::map::VdbMap run_sylva(const Scans& in, const sylva::map::MapConfig& config, sylva::map::SimdPath path,
                             int n_threads, Run& run) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                         n_threads > 0 ? std::size_t(n_threads) : std::size_t(tbb::this_task_arena::max_concurrency()));
  sylva::map::VdbMap map(config);
  map.set_simd(path);
  const double c0 = cpu_ms(), n = double(in.scans.size());
  sylva::map::IntegrationStats& sum = run.sum;
  for (std::size_t k = 0; k < in.scans.size(); ++k) {
    const auto t0 = clock_type::now();
    const auto st = map.integrate(in.scans[k].points, in.scans[k].origin, in.logits[k]);
    run.ms.push_back(ms_since(t0));
    sum.ms_rays += st.ms_rays / n, sum.ms_merge += st.ms_merge / n;
    sum.ms_hits += st.ms_hits / n, sum.ms_apply += st.ms_apply / n;
    sum.free_voxels += st.free_voxels / in.scans.size(), sum.hit_voxels += st.hit_voxels / in.scans.size();
    sum.ray_steps += st.ray_steps / in.scans.size();
  }
  run.cpu = (cpu_ms() - c0) / n;
  return map;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Every known voxel's occupancy and traversability, to compare the paths' maps byte for byte.
std::vector<std::pair<std::int16_t, float>> voxel_values(const sylva::map::VdbMap& map) {
  std::vector<std::pair<std::int16_t, float>> v;
  map.for_each_known([&](const Eigen::Vector3i& k, std::int16_t l) {
    v.emplace_back(l, float(map.traversability_probability(map.center(k)).value_or(-1.0)));
  });
  return v;
}

// Each path the CPU runs, `reps` times interleaved; medians of the per-scan means.
void compare_paths(const Scans& in, const sylva::map::MapConfig& config, int threads, int reps) {
  using sylva::map::SimdPath;
  std::vector<SimdPath> paths;
  for (SimdPath p : {SimdPath::Avx512, SimdPath::Avx2, SimdPath::Scalar})
    if (sylva::map::simd_supported(p)) paths.push_back(p);
  std::vector<std::vector<double>> wall(paths.size()), one(paths.size()), rays(paths.size());
  std::vector<std::vector<std::pair<std::int16_t, float>>> values(paths.size());
  for (int r = 0; r < reps; ++r)
    for (std::size_t i = 0; i < paths.size(); ++i) {
      Run all, single;
      const sylva::map::VdbMap map = run_sylva(in, config, paths[i], threads, all);
      run_sylva(in, config, paths[i], 1, single);
      wall[i].push_back(mean(all.ms)), one[i].push_back(mean(single.ms)), rays[i].push_back(single.sum.ms_rays);
      if (r == 0) values[i] = voxel_values(map);
    }
  bool identical = true;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    identical = identical && values[i] == values.front();
    std::printf("  path %-6s: %.2f ms/scan (all threads), %.2f ms/scan 1 thread, of which ray walk %.2f ms (medians of %d)\n",
                sylva::map::to_string(paths[i]), median(wall[i]), median(one[i]), median(rays[i]), reps);
  }
  std::printf("map_simd");
  for (std::size_t i = 0; i < paths.size(); ++i) std::printf(" %s_ms=%.2f", sylva::map::to_string(paths[i]), median(wall[i]));
  for (std::size_t i = 1; i < paths.size(); ++i)
    std::printf(" %s_vs_%s=%.3f 1thread_%s_vs_%s=%.3f", sylva::map::to_string(paths[i]), sylva::map::to_string(paths[0]),
                median(wall[i]) / median(wall[0]), sylva::map::to_string(paths[i]), sylva::map::to_string(paths[0]),
                median(one[i]) / median(one[0]));
  std::printf(" identical=%d\n", int(identical));
}

void print_phases(const sylva::map::IntegrationStats& st, const char* label) {
  std::printf("  phases (%s): rays %.1f, merge %.1f, hits %.1f, apply %.1f ms; %zu free + %zu hit voxels/scan, "
              "%zu ray steps/scan (%.2f ns/step)\n",
              label, st.ms_rays, st.ms_merge, st.ms_hits, st.ms_apply, st.free_voxels, st.hit_voxels, st.ray_steps,
              st.ms_rays * 1e6 / double(std::max<std::size_t>(1, st.ray_steps)));
}

void run_octomap(const Scans& in, const sylva::map::MapConfig& config, octomap::OcTree& tree, std::vector<double>& ms,
                 double& cpu) {
  tree.setProbHit(config.prob_hit);
  tree.setProbMiss(config.prob_miss);
  tree.setClampingThresMin(config.clamp_min);
  tree.setClampingThresMax(config.clamp_max);
  const double c0 = cpu_ms();
  for (const auto& w : in.scans) {
    octomap::Pointcloud pc;
    pc.reserve(w.points.size());
    for (const auto& p : w.points) pc.push_back(float(p.x()), float(p.y()), float(p.z()));
    const octomap::point3d origin(float(w.origin.x()), float(w.origin.y()), float(w.origin.z()));
    const auto t0 = clock_type::now();
    tree.insertPointCloud(pc, origin, config.max_range, false, false);
    ms.push_back(ms_since(t0));
  }
  cpu = (cpu_ms() - c0) / double(in.scans.size());
}

struct Args {
  int frames = 10, skip = 20, threads = 0, reps = 3;
  bool sylva_only = false;
  sylva::map::SimdPath path = sylva::map::default_simd_path();
  std::string seq;
};

std::optional<Args> parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--sylva-only") {
      a.sylva_only = true, --i;
      continue;
    }
    if (i + 1 >= argc) return std::fprintf(stderr, "%s needs a value\n", k.c_str()), std::nullopt;
    const std::string v = argv[i + 1];
    if (k == "--frames") a.frames = std::atoi(v.c_str());
    else if (k == "--skip") a.skip = std::atoi(v.c_str());
    else if (k == "--seq") a.seq = v;
    else if (k == "--threads") a.threads = std::atoi(v.c_str());
    else if (k == "--reps") a.reps = std::max(1, std::atoi(v.c_str()));
    else if (k == "--simd" && sylva::map::parse_simd_path(v)) a.path = *sylva::map::parse_simd_path(v);
    else return std::fprintf(stderr, "unknown argument %s %s\n", k.c_str(), v.c_str()), std::nullopt;
  }
  return a;
}

std::string ensure_sequence(const Args& a) {
  if (!a.seq.empty()) return a.seq;
  const std::string seq = (fs::temp_directory_path() / ("sylva_bench_map_ugv_" + std::to_string(a.skip + a.frames))).string();
  if (!sylva::io::is_sequence_dir(seq)) {
    sylva::sim::SimulateOptions opt;
    opt.preset = "ugv-trail";
    opt.frames = a.skip + a.frames;
    opt.seed = 1;
    opt.out = seq;
    sylva::sim::simulate_sequence(opt);
  }
  return seq;
}

}  // namespace

int main(int argc, char** argv) {
  sylva::keep_freed_memory_in_heap();
  try {
    std::optional<Args> args = parse(argc, argv);
    if (!args) return 2;
    const std::string seq = ensure_sequence(*args);
    const sylva::io::SequenceMeta meta = sylva::io::read_sequence_meta(seq);
    sylva::map::MapConfig config;  // 0.1 m, 30 m, OctoMap parameters
    const int frames = std::min(args->frames, meta.frames - args->skip);
    const Scans in = load_scans(seq, args->skip, frames, config);
    const sylva::map::SimdPath path = std::min(args->path, sylva::map::best_simd_path());
    std::printf("map bench: %s (%s), frames %d..%d, %.0f points/scan, voxel %.2f m, max range %.0f m, %s path\n",
                seq.c_str(), meta.lidar.model.c_str(), args->skip, args->skip + frames - 1, double(in.points) / frames,
                config.voxel_size, config.max_range, sylva::map::to_string(path));
    Run one, all;
    run_sylva(in, config, path, 1, one);
    const sylva::map::VdbMap map = run_sylva(in, config, path, args->threads, all);
    const int used_threads = args->threads > 0 ? args->threads : tbb::this_task_arena::max_concurrency();
    print_phases(all.sum, "all threads");
    print_phases(one.sum, "1 thread");
    std::printf("  per scan (all threads):");
    for (double x : all.ms) std::printf(" %.1f", x);
    std::printf("\n");
    compare_paths(in, config, args->threads, args->reps);
    if (args->sylva_only) {
      std::printf("sylva %d thread(s): %.1f ms/scan wall, %.1f ms CPU; 1 thread %.1f ms/scan wall, %.1f ms CPU\n",
                  used_threads, mean(all.ms), all.cpu, mean(one.ms), one.cpu);
      return 0;
    }
    std::vector<double> ms_octo;
    double octo_cpu = 0;
    octomap::OcTree tree(config.voxel_size);
    run_octomap(in, config, tree, ms_octo, octo_cpu);
    const Agreement a = compare(map, tree);
    const double sylva_ms = mean(all.ms), octo_ms = mean(ms_octo);
    std::printf("sylva  %d thread(s): %.1f ms/scan wall (max %.1f), %.1f ms CPU; 1 thread: %.1f ms/scan wall, %.1f ms CPU\n",
                used_threads, sylva_ms, *std::max_element(all.ms.begin(), all.ms.end()), all.cpu, mean(one.ms), one.cpu);
    std::printf("octomap insertPointCloud (1 thread): %.1f ms/scan wall, %.1f ms CPU\n", octo_ms, octo_cpu);
    // On a shared machine wall times depend on the other load; CPU time is the work done.
    std::printf("cpu-time ratio octomap / sylva: %.1f (all threads), %.1f (1 thread)\n", octo_cpu / all.cpu, octo_cpu / one.cpu);
    std::printf("memory: sylva %.1f MB (%zu voxels known, %zu occupied), octomap %.1f MB (%zu leaf nodes)\n",
                map.memory_mb(), map.num_known(), map.num_occupied(), double(tree.memoryUsage()) / (1024.0 * 1024.0),
                tree.getNumLeafNodes());
    std::printf("agreement: %zu same, %zu differ (%zu known only to sylva, %zu only to octomap)\n", a.same, a.differ,
                a.sylva_only, a.octomap_only);
    std::printf("vdb_vs_octomap speedup=%.1f agreement=%.6f sylva_ms=%.2f octomap_ms=%.1f\n", octo_ms / sylva_ms,
                a.fraction(), sylva_ms, octo_ms);
  } catch (const sylva::Error& e) {
    std::fprintf(stderr, "sylva_bench_map: error: %s\n", e.message().c_str());
    return 1;
  }
  return 0;
}
