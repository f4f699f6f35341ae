// Simulator speed (issue 3 target: >= 10 OS1-64 scans per second on 2 cores).
#include <memory>

#include <benchmark/benchmark.h>

#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva/sim/trajectory.hpp"

using namespace sylva;
using namespace sylva::sim;

namespace {
struct UgvWorld {
  Preset preset = sim::preset("ugv-trail");
  World world = generate_world(preset.world);
  Scene scene{world};
  PlatformTrajectory traj = PlatformTrajectory::plan(world, preset.platform, preset.trajectory, 30.0, 1);
};
UgvWorld& ugv() {
  static UgvWorld w;  // built once: world generation is timed separately
  return w;
}

void scan_bench(benchmark::State& state, const char* model_name) {
  UgvWorld& w = ugv();
  const LidarModel model = lidar_model(model_name);
  const auto pose = [&](double t) { return w.traj.at(t).pose * w.preset.T_base_lidar; };
  std::size_t points = 0;
  double t = 3.0;  // moving
  for (auto _ : state) {
    const PointCloud c = simulate_scan(w.scene, model, pose, t, 1);
    points = c.size();
    t += 0.1;
    if (t > 25.0) t = 3.0;
  }
  state.counters["points"] = double(points);
  state.counters["scans/s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}
}  // namespace

static void BM_SimScanOs1_64(benchmark::State& s) { scan_bench(s, "os1-64"); }
BENCHMARK(BM_SimScanOs1_64)->Unit(benchmark::kMillisecond)->UseRealTime();
static void BM_SimScanXt32(benchmark::State& s) { scan_bench(s, "xt32"); }
BENCHMARK(BM_SimScanXt32)->Unit(benchmark::kMillisecond)->UseRealTime();
static void BM_SimScanOs1_128(benchmark::State& s) { scan_bench(s, "os1-128"); }
BENCHMARK(BM_SimScanOs1_128)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_SimWorldAndScene(benchmark::State& state) {
  const Preset p = sim::preset("ugv-trail");
  for (auto _ : state) {
    const World w = generate_world(p.world);
    Scene scene(w);
    benchmark::DoNotOptimize(&scene);
  }
}
BENCHMARK(BM_SimWorldAndScene)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
