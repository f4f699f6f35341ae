// `sylva run` end to end on a short simulated sequence (issue 7): every output, the report's blocks
// and timing keys, --scores labels / model, --no-grid; SIGINT finishes with valid outputs.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <thread>
#include <nlohmann/json.hpp>

#include "sylva/io/image.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva_testing.hpp"

namespace fs = std::filesystem;

namespace {

int run_sylva(const std::string& args, const sylva::testing::TempDir& dir) { return sylva::testing::sylva_cli(args, dir); }

const std::string& sequence() {  // one short simulated forest sequence for all tests
  static sylva::testing::TempDir dir;
  static const std::string seq = [] {
    const std::string s = dir.file("seq");
    EXPECT_EQ(run_sylva("simulate --preset backpack-forest --frames 12 --seed 3 --out " + s, dir), 0);
    return s;
  }();
  return seq;
}

void expect_outputs(const std::string& out, std::size_t frames) {
  for (const char* f : {"trajectory.tum", "map.vdb", "map.ply", "traversability.png", "report.json"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  EXPECT_EQ(r["frames"].get<std::size_t>(), frames);
  EXPECT_EQ(sylva::io::read_tum(out + "/trajectory.tum").size(), frames);
  const sylva::io::Image8 im = sylva::io::read_png(out + "/traversability.png");
  EXPECT_GT(im.width, 10);
}

}  // namespace

TEST(RunCli, LabelsWritesEverything) {
  sylva::testing::TempDir dir;
  const std::string out = dir.file("out");
  ASSERT_EQ(run_sylva("run " + sequence() + " --out " + out + " --scores labels --mcap " + dir.file("results.mcap"), dir), 0)
      << sylva::testing::slurp(dir.file("log"));
  expect_outputs(out, 12);
  // The results as ROS 2 messages (issue 10): one Odometry and /tf per frame, the cloud, the grid, the Path.
  ASSERT_EQ(run_sylva("info " + dir.file("results.mcap") + " --json", dir), 0);
  const nlohmann::json bag = nlohmann::json::parse(sylva::testing::slurp(dir.file("log")));
  std::map<std::string, int> count;
  for (const auto& t : bag["topics"]) count[t["type"].get<std::string>()] = t["message_count"].get<int>();
  EXPECT_EQ(count["nav_msgs/msg/Odometry"], count["tf2_msgs/msg/TFMessage"]);
  EXPECT_GT(count["nav_msgs/msg/Odometry"], 0);
  EXPECT_EQ(count["sensor_msgs/msg/PointCloud2"], 1);
  EXPECT_EQ(count["grid_map_msgs/msg/GridMap"], 1);
  EXPECT_EQ(count["nav_msgs/msg/Path"], 1);
  const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  for (const char* s : {"odometry", "classification", "mapping", "grid", "total"})
    for (const char* k : {"mean", "p50", "p95", "max"}) EXPECT_TRUE(r["timing_ms"][s].contains(k)) << s << " " << k;
  EXPECT_GT(r["hz"].get<double>(), 0.0);
  EXPECT_GT(r["peak_rss_mb"].get<double>(), 0.0);
  // The simulated platforms start standing still: over a few frames the path can be too short to align.
  EXPECT_EQ(r["odometry"]["degenerate_frames"].get<int>(), 0);  // issue 24: a forest trail is not degenerate
  if (r["odometry"].contains("ate_rmse_m")) {
    for (const char* k : {"ate_rmse_m", "rpe_percent", "rpe_percent_by_length", "path_length_m"})
      EXPECT_TRUE(r["odometry"].contains(k)) << k;
    EXPECT_LT(r["odometry"]["ate_rmse_m"].get<double>(), 0.2);
  }
  EXPECT_GT(r["map"]["voxels_occupied"].get<int>(), 1000);
  EXPECT_GT(r["map"]["voxel_traversability_accuracy"].get<double>(), 0.98);
  for (const char* k : {"false_obstacle_percent", "obstacle_recall", "steep_cells_standard", "steep_cells_merged"})
    EXPECT_TRUE(r["grid"].contains(k)) << k;  // the grid block of `sylva grid`
  EXPECT_TRUE(fs::exists(out + "/map/evaluation.png"));
  EXPECT_FALSE(r.contains("classification"));  // no network ran
  EXPECT_LE(r["pipeline"]["queue_high_water"]["mapping"].get<int>(), r["pipeline"]["queue_capacity"].get<int>());
}

TEST(RunCli, ModelScoresGtPosesNoGrid) {
  sylva::testing::TempDir dir;
  const std::string out = dir.file("out");
  ASSERT_EQ(run_sylva("run " + sequence() + " --out " + out + " --frames 4 --poses gt --no-grid --model " SYLVA_SOURCE_DIR
                      "/models/traversability.pt", dir), 0)
      << sylva::testing::slurp(dir.file("log"));
  expect_outputs(out, 4);
  const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  EXPECT_FALSE(r.contains("grid"));
  EXPECT_FALSE(r.contains("odometry"));  // ground-truth poses: nothing to evaluate
  EXPECT_GT(r["classification"]["miou"].get<double>(), 30.0);
  EXPECT_GT(r["map"]["voxel_traversability_accuracy"].get<double>(), 0.8);
  EXPECT_EQ(r["map"]["traversability_input"], "network scores");
}

TEST(RunCli, SigintWritesValidOutputs) {
  sylva::testing::TempDir dir;
  const std::string out = dir.file("out");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = dir.file("log");
    freopen(log.c_str(), "w", stdout);
    freopen(log.c_str(), "a", stderr);
    execl(SYLVA_BINARY, SYLVA_BINARY, "--progress", "run", sequence().c_str(), "--out", out.c_str(), "--scores", "labels",
          "--queue", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupt once the first frame is through (the progress line), so the handler is installed.
  for (int i = 0; i < 400 && sylva::testing::slurp(dir.file("log")).find("run: frame") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << sylva::testing::slurp(dir.file("log"));
  ASSERT_EQ(WEXITSTATUS(status), 0) << sylva::testing::slurp(dir.file("log"));
  const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  const std::size_t frames = r["frames"].get<std::size_t>();
  EXPECT_GE(frames, 1u);
  EXPECT_LE(frames, 12u);
  expect_outputs(out, frames);
  if (frames < 12) {
    EXPECT_TRUE(r["interrupted"].get<bool>());
  }
}

TEST(RunCli, Errors) {
  sylva::testing::TempDir dir;
  EXPECT_EQ(run_sylva("run " + dir.file("nothing") + " --out " + dir.file("x"), dir), 1);
  EXPECT_EQ(sylva::testing::slurp(dir.file("log")).rfind("sylva: error: ", 0), 0u);
  EXPECT_EQ(run_sylva("run " + sequence() + " --out " + dir.file("x") + " --scores paint", dir), 2);
  EXPECT_EQ(run_sylva("run " + sequence() + " --out " + dir.file("x") + " --model " + dir.file("none.pt"), dir), 1);
}
