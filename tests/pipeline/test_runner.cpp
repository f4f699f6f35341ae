// The stage wiring without the binary (issue 19): the runner's threads, order, queues, fault gate,
// IMU slicing, interrupt and error paths on an in-memory source with stages that record what they
// see; the commands as library calls on a small simulated sequence; the config tree.
#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/pipeline/observers.hpp"
#include "sylva/pipeline/runner.hpp"
#include "sylva/pipeline/system.hpp"
#include "sylva/pipeline/system_config.hpp"
#include "sylva/sim/sequence.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
using namespace sylva::pipeline;

namespace {

// Scans of 200 points at 10 Hz (scan k spans [k / 10, k / 10 + 0.09] s), IMU at 100 Hz; scan
// `tiny` has 5 points (the gate skips it).
class FakeSource : public FrameSource {
 public:
  FakeSource(std::size_t frames, std::size_t tiny) : tiny_(tiny) {
    info_.path = "fake", info_.kind = "fake", info_.frames = frames;
    for (std::size_t i = 0; i < frames * 10; ++i) imu_.push_back({double(i) * 0.01, {0, 0, 9.81}, {0, 0, 0}});
  }
  PointCloud read_scan(std::size_t k) const override {
    PointCloud c;
    c.stamp = double(k) * 0.1;
    const std::size_t n = k == tiny_ ? 5 : 200;
    for (std::size_t i = 0; i < n; ++i) {
      c.xyz.emplace_back(1.0 + double(i), 0.0, 0.0);
      c.time.push_back(float(0.09 * double(i) / double(n - 1)));
    }
    return c;
  }

 private:
  std::size_t tiny_;
};

// Records the frames and threads it sees; throws at frame `fail_at`.
class ProbeStage : public Stage {
 public:
  ProbeStage(StageId id, std::size_t fail_at = ~std::size_t(0)) : id_(id), fail_at_(fail_at) {}
  StageId id() const override { return id_; }
  void process(Frame& f) override {
    if (f.index == fail_at_) throw Error("probe failure", std::to_string(f.index));
    order.push_back(f.index);
    threads.insert(std::this_thread::get_id());
    f.ms[std::size_t(id_)] = 1.0;
  }
  std::vector<std::size_t> order;
  std::set<std::thread::id> threads;

 private:
  StageId id_;
  std::size_t fail_at_;
};

class ProbeObserver : public Observer {
 public:
  void observe(const Frame& f) override {
    order.push_back(f.index);
    imu.push_back(f.imu.size());
    if (!f.imu.empty()) last_imu_t.push_back(f.imu.back().t);
  }
  std::vector<std::size_t> order, imu;
  std::vector<double> last_imu_t;
};

}  // namespace

TEST(Runner, StagesRunInOrderOnTheirThreadsAndTheGateSkipsBadScans) {
  FakeSource source(20, 7);
  std::vector<std::string> warnings;
  std::mutex m;
  Runner runner(source, RunnerConfig{2}, RunnerCallbacks{[&](const std::string& w) {
                  std::lock_guard lock(m);
                  warnings.push_back(w);
                }});
  auto* pose = static_cast<ProbeStage*>(&runner.add(std::make_unique<ProbeStage>(StageId::Odometry)));
  auto* cls = static_cast<ProbeStage*>(&runner.add(std::make_unique<ProbeStage>(StageId::Classification)));
  auto* map = static_cast<ProbeStage*>(&runner.add(std::make_unique<ProbeStage>(StageId::Mapping)));
  auto* grid = static_cast<ProbeStage*>(&runner.add(std::make_unique<ProbeStage>(StageId::Grid)));
  ProbeObserver obs;
  runner.observe(obs);
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.processed, 19u);
  EXPECT_EQ(stats.skipped["count"], 1);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("scan 7 skipped: too few points"), std::string::npos);
  std::vector<std::size_t> expected;
  for (std::size_t k = 0; k < 20; ++k)
    if (k != 7) expected.push_back(k);
  for (ProbeStage* s : {pose, cls, map, grid}) EXPECT_EQ(s->order, expected);
  EXPECT_EQ(obs.order, expected);
  // One thread per group: pose | classification | mapping + grid, none shared between groups.
  for (ProbeStage* s : {pose, cls, map, grid}) EXPECT_EQ(s->threads.size(), 1u);
  EXPECT_EQ(map->threads, grid->threads);
  EXPECT_NE(*pose->threads.begin(), *cls->threads.begin());
  EXPECT_NE(*cls->threads.begin(), *map->threads.begin());
  EXPECT_EQ(stats.threads, 5u);  // reader + 3 groups + observers
  for (const auto& [name, high] : stats.queue_high_water.items()) EXPECT_LE(high.get<int>(), 2) << name;
}

TEST(Runner, EachFrameGetsTheImuSamplesUpToItsScanEnd) {
  FakeSource source(10, 4);  // scan 4 skipped: its samples go to scan 5
  Runner runner(source, RunnerConfig{});
  runner.add(std::make_unique<ProbeStage>(StageId::Odometry));
  ProbeObserver obs;
  runner.observe(obs);
  runner.run();
  ASSERT_EQ(obs.order.size(), 9u);
  std::size_t total = 0;
  for (std::size_t i = 0; i < obs.order.size(); ++i) {
    const double end = double(obs.order[i]) * 0.1 + 0.09;
    EXPECT_LE(obs.last_imu_t[i], end + 1e-9);
    EXPECT_GT(obs.last_imu_t[i], end - 0.01 - 1e-9);  // no sample left behind
    total += obs.imu[i];
  }
  EXPECT_EQ(obs.imu[0], 10u);  // t = 0.00 .. 0.09
  EXPECT_EQ(obs.imu[4], 20u);  // scan 5 takes scan 4's samples too
  EXPECT_EQ(total, 100u);  // 0.00 .. 0.99: every sample up to scan 9's end
}

TEST(Runner, AnErrorInAStageStopsTheRunAndIsRethrown) {
  FakeSource source(50, 1000);
  Runner runner(source, RunnerConfig{1});
  runner.add(std::make_unique<ProbeStage>(StageId::Odometry));
  runner.add(std::make_unique<ProbeStage>(StageId::Mapping, 12));
  ProbeObserver obs;
  runner.observe(obs);
  EXPECT_EQ(sylva::testing::error_of([&] { runner.run(); }), "probe failure (12)");
  EXPECT_LE(obs.order.size(), 12u);
}

TEST(Runner, StopFlagEndsTheRunWithTheFramesSoFar) {
  FakeSource source(1000, 100000);
  std::atomic<bool> stop{false};
  Runner runner(source, RunnerConfig{1}, RunnerCallbacks{[](const std::string&) {}, &stop});
  runner.add(std::make_unique<ProbeStage>(StageId::Odometry));
  FrameCallback stopper([&](const Frame& f) {
    if (f.index == 5) stop.store(true);
  });
  runner.observe(stopper);
  const RunStats stats = runner.run();
  EXPECT_TRUE(stats.interrupted);
  EXPECT_GE(stats.processed, 6u);
  EXPECT_LT(stats.processed, 20u);  // queues of one frame: only what was in flight
}

TEST(Runner, StagesMustComeInPipelineOrder) {
  FakeSource source(1, 100);
  Runner runner(source, RunnerConfig{});
  runner.add(std::make_unique<ProbeStage>(StageId::Mapping));
  EXPECT_NE(sylva::testing::error_of([&] { runner.add(std::make_unique<ProbeStage>(StageId::Odometry)); }).find("pipeline order"),
            std::string::npos);
}

// The commands as library calls (no binary): map and run on a short simulated trail.
TEST(System, CommandsAsLibraryCalls) {
  sylva::testing::TempDir dir;
  sim::SimulateOptions sim;
  sim.preset = "ugv-trail", sim.frames = 5, sim.seed = 9, sim.camera = true, sim.out = dir.file("seq");
  sim::simulate_sequence(sim, {});
  SystemRequest r;
  r.command = Command::Map;
  r.input = sim.out, r.out = dir.file("map");
  const nlohmann::json map = run_command(r);
  EXPECT_EQ(map["frames"], 5);
  EXPECT_EQ(map["scores"], "labels");
  EXPECT_GT(map["map"]["voxel_traversability_accuracy"].get<double>(), 0.95);
  r.command = Command::Run, r.out = dir.file("run"), r.model = SYLVA_SOURCE_DIR "/models/traversability.pt";
  const nlohmann::json run = run_command(r);
  EXPECT_EQ(run["grid"]["semantics"], "camera");  // the sequence has images: Overcoming Nature Fig. 4
  EXPECT_GT(run["fusion"]["projected_points"].get<std::size_t>(), 1000u);
  for (const char* s : {"odometry", "redeskew", "segmentation", "fusion", "classification", "mapping", "grid", "total"})
    EXPECT_TRUE(run["timing_ms"].contains(s)) << s;
  EXPECT_EQ(io::read_tum(dir.file("run/trajectory.tum")).size(), 5u);
  // Without evaluation: no metric blocks, the same stages.
  r.evaluate = false, r.out = dir.file("noeval");
  const nlohmann::json noeval = run_command(r);
  EXPECT_FALSE(noeval["map"].contains("voxel_traversability_accuracy"));
  EXPECT_FALSE(noeval["grid"].contains("obstacle_recall"));
  EXPECT_FALSE(noeval.contains("classification"));
  // A plan that cannot work is one error.
  r.command = Command::Grid, r.semantics = "network";
  EXPECT_NE(sylva::testing::error_of([&] { run_command(r); }).find("--scores model"), std::string::npos);
}

TEST(SystemConfig, DefaultsRoundTripAndErrorsNameTheKey) {
  sylva::testing::TempDir dir;
  sylva::testing::spit(dir.file("all.yaml"), default_config_yaml());
  EXPECT_EQ(to_yaml(load_system_config(dir.file("all.yaml"))), to_yaml(SystemConfig{}));
  sylva::testing::spit(dir.file("one.yaml"), "map:\n  voxel_size: 0.2\ngrid:\n  robot_height: 1.5\n");
  const SystemConfig c = load_system_config(dir.file("one.yaml"));
  EXPECT_EQ(c.map.voxel_size, 0.2);
  EXPECT_EQ(c.grid.robot_height, 1.5);
  EXPECT_EQ(c.odometry.voxel_size, odometry::OdometryConfig{}.voxel_size);
  sylva::testing::spit(dir.file("typo.yaml"), "map:\n  voxel_sise: 0.2\n");
  EXPECT_NE(sylva::testing::error_of([&] { load_system_config(dir.file("typo.yaml")); }).find("voxel_sise"), std::string::npos);
  sylva::testing::spit(dir.file("bad.yaml"), "map:\n  voxel_size: -1\n");
  try {
    load_system_config(dir.file("bad.yaml"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context(), "map.voxel_size");
  }
}
