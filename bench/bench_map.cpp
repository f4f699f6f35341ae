// sylva's VDB map against OctoMap (issue 6): the same simulated OS1-64 scans (ugv-trail), the
// same ground-truth poses and points, 0.1 m, 30 m max range, OctoMap's log-odds parameters.
// Prints per-scan integration times, map memory, the agreement of voxel states and, last,
//   vdb_vs_octomap speedup=<octomap / sylva> agreement=<fraction> sylva_ms=<per scan> octomap_ms=<per scan>
//
//   sylva_bench_map [--frames N] [--skip K] [--seq DIR] [--threads T] [--sylva-only] [--scalar]
// --scalar: the scalar ray walk instead of the AVX-512 one (same voxels).
// Without --seq it simulates `ugv-trail --frames K+N --seed 1` into the temp directory once.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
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

}  // namespace

int main(int argc, char** argv) {
  sylva::keep_freed_memory_in_heap();
  int frames = 10, skip = 20, threads = 0;
  bool sylva_only = false, scalar = false;
  std::string seq;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--sylva-only" || a == "--scalar") {
      (a == "--scalar" ? scalar : sylva_only) = true, --i;
      continue;
    }
    if (i + 1 >= argc) return std::fprintf(stderr, "%s needs a value\n", a.c_str()), 2;
    if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--skip") skip = std::atoi(argv[i + 1]);
    else if (a == "--seq") seq = argv[i + 1];
    else if (a == "--threads") threads = std::atoi(argv[i + 1]);
    else return std::fprintf(stderr, "unknown argument %s\n", a.c_str()), 2;
  }
  try {
    if (seq.empty()) {
      seq = (fs::temp_directory_path() / ("sylva_bench_map_ugv_" + std::to_string(skip + frames))).string();
      if (!sylva::io::is_sequence_dir(seq)) {
        sylva::sim::SimulateOptions opt;
        opt.preset = "ugv-trail";
        opt.frames = skip + frames;
        opt.seed = 1;
        opt.out = seq;
        sylva::sim::simulate_sequence(opt);
      }
    }
    const sylva::io::SequenceMeta meta = sylva::io::read_sequence_meta(seq);
    const sylva::io::Trajectory gt = sylva::io::read_tum((fs::path(seq) / "gt" / "poses_imu.tum").string());
    const sylva::SE3 T_bl = sylva::io::from_pose_array(meta.lidar.T_base_lidar);
    sylva::map::MapConfig config;  // 0.1 m, 30 m, OctoMap parameters
    frames = std::min(frames, meta.frames - skip);
    std::vector<sylva::odometry::WorldScan> scans;
    std::vector<std::vector<float>> logits;
    std::size_t points = 0;
    for (int k = skip; k < skip + frames; ++k) {
      const sylva::PointCloud scan = sylva::io::read_sequence_scan(seq, k).cloud;
      const auto [t0, t1] = sylva::scan_time_span(scan);
      sylva::odometry::WorldScan w = sylva::odometry::world_scan(scan, T_bl, sylva::io::pose_at(gt, t0),
                                                       sylva::io::pose_at(gt, t1), meta.lidar.min_range);
      // Both maps get the very same float coordinates (OctoMap's point3d is float).
      for (auto& p : w.points) p = p.cast<float>().cast<double>();
      w.origin = w.origin.cast<float>().cast<double>();
      points += w.points.size();
      std::vector<float> scores(w.labels.size(), std::nanf(""));
      for (std::size_t i = 0; i < w.labels.size(); ++i)
        if (const auto t = sylva::traversability_target(w.labels[i])) scores[i] = *t;
      logits.push_back(sylva::map::score_logits(scores, config.score_clamp));
      scans.push_back(std::move(w));
    }
    std::printf("map bench: %s (%s), frames %d..%d, %.0f points/scan, voxel %.2f m, max range %.0f m, %s ray walk\n",
                seq.c_str(), meta.lidar.model.c_str(), skip, skip + frames - 1, double(points) / frames,
                config.voxel_size, config.max_range, [&] {
                  sylva::map::VdbMap probe(config);
                  probe.set_simd(!scalar);
                  return probe.simd() ? "AVX-512" : "scalar";
                }());

    auto run_sylva = [&](int n_threads, std::vector<double>& ms, sylva::map::IntegrationStats& sum, double& cpu) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                             n_threads > 0 ? std::size_t(n_threads) : std::size_t(tbb::this_task_arena::max_concurrency()));
      sylva::map::VdbMap map(config);
      map.set_simd(!scalar);
      const double c0 = cpu_ms();
      for (std::size_t k = 0; k < scans.size(); ++k) {
        const auto t0 = clock_type::now();
        const auto st = map.integrate(scans[k].points, scans[k].origin, logits[k]);
        ms.push_back(ms_since(t0));
        sum.ms_rays += st.ms_rays / double(scans.size()), sum.ms_merge += st.ms_merge / double(scans.size());
        sum.ms_hits += st.ms_hits / double(scans.size()), sum.ms_apply += st.ms_apply / double(scans.size());
        sum.free_voxels += st.free_voxels / scans.size(), sum.hit_voxels += st.hit_voxels / scans.size();
        sum.ray_steps += st.ray_steps / scans.size();
      }
      cpu = (cpu_ms() - c0) / double(scans.size());
      return map;
    };
    std::vector<double> ms_one, ms_all;
    sylva::map::IntegrationStats st_one, st_all;
    double cpu_one = 0, cpu_all = 0;
    run_sylva(1, ms_one, st_one, cpu_one);
    const sylva::map::VdbMap map = run_sylva(threads, ms_all, st_all, cpu_all);
    const int used_threads = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();

    for (const auto* st : {&st_all, &st_one})
      std::printf("  phases (%s): rays %.1f, merge %.1f, hits %.1f, apply %.1f ms; %zu free + %zu hit voxels/scan, "
                  "%zu ray steps/scan (%.2f ns/step)\n",
                  st == &st_one ? "1 thread" : "all threads", st->ms_rays, st->ms_merge, st->ms_hits, st->ms_apply,
                  st->free_voxels, st->hit_voxels, st->ray_steps, st->ms_rays * 1e6 / double(std::max<std::size_t>(1, st->ray_steps)));
    std::printf("  per scan (all threads):");
    for (double x : ms_all) std::printf(" %.1f", x);
    std::printf("\n");
    if (sylva_only) {
      std::printf("sylva %d thread(s): %.1f ms/scan wall, %.1f ms CPU; 1 thread %.1f ms/scan wall, %.1f ms CPU\n",
                  used_threads, mean(ms_all), cpu_all, mean(ms_one), cpu_one);
      return 0;
    }
    octomap::OcTree tree(config.voxel_size);
    tree.setProbHit(config.prob_hit);
    tree.setProbMiss(config.prob_miss);
    tree.setClampingThresMin(config.clamp_min);
    tree.setClampingThresMax(config.clamp_max);
    std::vector<double> ms_octo;
    const double octo_c0 = cpu_ms();
    for (const auto& w : scans) {
      octomap::Pointcloud pc;
      pc.reserve(w.points.size());
      for (const auto& p : w.points) pc.push_back(float(p.x()), float(p.y()), float(p.z()));
      const octomap::point3d origin(float(w.origin.x()), float(w.origin.y()), float(w.origin.z()));
      const auto t0 = clock_type::now();
      tree.insertPointCloud(pc, origin, config.max_range, false, false);
      ms_octo.push_back(ms_since(t0));
    }
    const double octo_cpu = (cpu_ms() - octo_c0) / double(scans.size());

    const Agreement a = compare(map, tree);
    const double sylva_ms = mean(ms_all), octo_ms = mean(ms_octo);
    std::printf("sylva  %d thread(s): %.1f ms/scan wall (max %.1f), %.1f ms CPU; 1 thread: %.1f ms/scan wall, %.1f ms CPU\n",
                used_threads, sylva_ms, *std::max_element(ms_all.begin(), ms_all.end()), cpu_all, mean(ms_one), cpu_one);
    std::printf("octomap insertPointCloud (1 thread): %.1f ms/scan wall, %.1f ms CPU\n", octo_ms, octo_cpu);
    // On a shared machine wall times depend on the other load; CPU time is the work done.
    std::printf("cpu-time ratio octomap / sylva: %.1f (all threads), %.1f (1 thread)\n", octo_cpu / cpu_all,
                octo_cpu / cpu_one);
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
