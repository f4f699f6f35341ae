// Runs the real `sylva` binary: exit codes and the one-line error contract
// (docs/ARCHITECTURE.md, "Command line").
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sylva_testing.hpp"

using sylva::testing::data;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

Result run(const std::string& args) {
  sylva::testing::TempDir dir;
  const std::string cmd = std::string(SYLVA_BINARY) + " " + args + " >" + dir.file("out") + " 2>" + dir.file("err");
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = sylva::testing::slurp(dir.file("out"));
  r.err = sylva::testing::slurp(dir.file("err"));
  return r;
}

// Shell-quoted path (built in steps: g++ 12 warns falsely (-Wrestrict) on "'" + string).
std::string q(const std::filesystem::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

void expect_one_error_line(const Result& r) {
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.rfind("sylva: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST(Cli, InfoLasJson) {
  SYLVA_REQUIRE_DATA("forest/lidR_MixedConifer.las");
  const Result r = run("info " + q(data("forest/lidR_MixedConifer.las")) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"], 37657);
  EXPECT_EQ(j["class_field"], "classification");
  EXPECT_EQ(j["class_histogram"]["2"], 5820);
  EXPECT_EQ(j["kind"], "las");
  EXPECT_TRUE(j.contains("bounds"));
}

TEST(Cli, InfoKittiScanWithLabels) {
  SYLVA_REQUIRE_DATA("kitti00/labels/000000.label");
  // Labels found beside the scan in the SemanticKITTI layout...
  Result r = run("info " + q(data("kitti00/velodyne/000000.bin")) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"], 124668);
  EXPECT_EQ(j["class_histogram"]["40"], 34228);
  // ...or given explicitly.
  r = run("info " + q(data("kitti00/velodyne/000000.bin")) + " --labels " + q(data("kitti00/labels/000000.label")) +
          " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["class_histogram"]["70"], 27123);
  // A scan without labels has no histogram.
  r = run("info " + q(data("kitti00/velodyne/000004.bin")) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("class_histogram"));
  // Text output names the format and the count.
  r = run("info " + q(data("kitti00/velodyne/000000.bin")));
  EXPECT_NE(r.out.find("points: 124668"), std::string::npos) << r.out;
}

TEST(Cli, InfoOtherKinds) {
  SYLVA_REQUIRE_DATA("kitti00/calib.txt");
  for (const char* f : {"kitti00", "kitti00/calib.txt", "kitti00/poses.txt", "trajectories/fr2_desk_ORB.txt",
                        "rellis3d/frame000104-1581624663_170.ply", "forest/TreeLS_pine_plot.las"}) {
    const Result r = run("info " + q(data(f)) + " --json");
    EXPECT_EQ(r.code, 0) << f << ": " << r.err;
    EXPECT_NO_THROW(nlohmann::json::parse(r.out)) << f;
  }
  const auto seq = nlohmann::json::parse(run("info " + q(data("kitti00")) + " --json").out);
  EXPECT_EQ(seq["scans"], 6);
  EXPECT_EQ(seq["label_files"], 3);
}

TEST(Cli, ErrorsAreOneLineAndExit1) {
  Result r = run("info /nonexistent");
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("/nonexistent"), std::string::npos);
  SYLVA_REQUIRE_DATA("forest/lidR_Megaplot.las");
  sylva::testing::TempDir dir;
  const std::string cut = sylva::testing::truncated_copy(data("forest/lidR_Megaplot.las"), 100000, dir, "cut.las");
  r = run("info " + q(cut));
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
  r = run("info " + q(data("kitti00/velodyne/000000.bin")) + " --labels " + q(data("kitti00/labels/000001.label")));
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
}

TEST(Cli, NavigateBadOptionsAreOneLineErrors) {
  sylva::testing::TempDir dir;
  for (const char* bad : {"--map octomap", "--preset rover", "--distance -5"}) {
    const Result r = run(std::string("navigate --out ") + q(dir.file("nav")) + " " + bad);
    EXPECT_EQ(r.code, 1) << bad;
    expect_one_error_line(r);
  }
  EXPECT_EQ(run("navigate --map merged").code, 2);  // --out is required
}

TEST(Cli, UsageErrorsExit2) {
  Result r = run("info --no-such-flag x");
  EXPECT_EQ(r.code, 2);
  expect_one_error_line(r);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("info").code, 2);
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("info --help").code, 0);
  EXPECT_EQ(run("--version").code, 0);
}

TEST(Cli, ConvertRoundTrip) {
  SYLVA_REQUIRE_DATA("rellis3d/frame000104-1581624663_170.ply");
  sylva::testing::TempDir dir;
  ASSERT_EQ(run("convert " + q(data("rellis3d/frame000104-1581624663_170.ply")) + " " + q(dir.file("s.pcd"))).code, 0);
  const auto j = nlohmann::json::parse(run("info " + q(dir.file("s.pcd")) + " --json").out);
  EXPECT_EQ(j["points"], 131072);
  EXPECT_NE(std::find(j["fields"].begin(), j["fields"].end(), "range"), j["fields"].end());
  EXPECT_EQ(run("convert " + q(data("trajectories/fr2_desk_ORB.txt")) + " " + q(dir.file("t.kitti"))).code, 0);
  EXPECT_EQ(nlohmann::json::parse(run("info " + q(dir.file("t.kitti")) + " --json").out)["poses"], 2893);
  const Result bad = run("convert " + q(data("kitti00/calib.txt")) + " " + q(dir.file("x.ply")));
  EXPECT_EQ(bad.code, 1);
  expect_one_error_line(bad);
}

TEST(Cli, SimulateWritesASequenceInfoDescribes) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq");
  Result r = run("simulate --preset harvester --frames 2 --seed 3 --out " + q(seq));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 frames"), std::string::npos) << r.out;
  r = run("info " + q(seq) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scans"], 2);
  EXPECT_EQ(j["lidar"]["model"], "os1-128");
  EXPECT_EQ(run("simulate --preset moon --frames 2 --out " + q(seq)).code, 2);
  EXPECT_EQ(run("simulate --frames 0 --out " + q(seq)).code, 2);
  // A damaged sequence is a one-line error.
  std::filesystem::remove(std::filesystem::path(seq) / "scans" / "000001.ply");
  r = run("info " + q(seq));
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
}

TEST(Cli, EvalTrajectoryReproducesEvo) {
  SYLVA_REQUIRE_DATA("trajectories/KITTI_00_ORB.txt");
  const std::string gt = q(data("trajectories/KITTI_00_gt.txt"));
  Result r = run("eval trajectory --gt " + gt + " --est " + q(data("trajectories/KITTI_00_ORB.txt")) +
                 " --align se3 --delta 10 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["ate_rmse_m"].get<double>(), 1.30345, 1e-4);
  EXPECT_NEAR(j["rpe"]["rmse"].get<double>(), 0.22626, 1e-4);
  r = run("eval trajectory --gt " + gt + " --est " + q(data("trajectories/KITTI_00_SPTAM.txt")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("rmse 3.738488 m"), std::string::npos) << r.out;
  EXPECT_EQ(run("eval trajectory --gt " + gt + " --est " + gt + " --align affine").code, 2);
  r = run("eval trajectory --gt " + gt + " --est " + q(data("kitti00/calib.txt")));
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
}

TEST(Cli, OdometryOnASimulatedSequenceWritesTrajectoryAndReport) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq"), out = dir.file("out");
  ASSERT_EQ(run("simulate --preset backpack-forest --frames 30 --seed 5 --out " + q(seq)).code, 0);
  Result r = run("odometry " + q(seq) + " --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rep = nlohmann::json::parse(sylva::testing::slurp(std::filesystem::path(out) / "report.json"));
  EXPECT_EQ(rep["frames"], 30);
  EXPECT_GT(rep["hz"].get<double>(), 0.0);
  for (const char* k : {"mean", "p50", "p95", "max"}) EXPECT_TRUE(rep["timing_ms"]["odometry"].contains(k));
  // 30 frames of a walk that starts with 2 s at rest: a few decimetres at most.
  EXPECT_LT(rep["odometry"]["ate_rmse_m"].get<double>(), 0.2);
  EXPECT_GT(rep["peak_rss_mb"].get<double>(), 0.0);
  const auto traj = nlohmann::json::parse(run("info " + q(out + "/trajectory.tum") + " --json").out);
  EXPECT_EQ(traj["poses"], 30);
  r = run("odometry " + q(seq) + " --out " + q(out) + " --no-imu");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("LiDAR only"), std::string::npos);
  // A typo in the config is named.
  sylva::testing::spit(dir.file("bad.yaml"), "voxel_sise: 1\n");
  r = run("odometry " + q(seq) + " --out " + q(out) + " --config " + q(dir.file("bad.yaml")));
  EXPECT_EQ(r.code, 1);
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("voxel_sise"), std::string::npos);
}

TEST(Cli, OdometryOnTheRealKittiScans) {
  SYLVA_REQUIRE_DATA("kitti00/velodyne/000005.bin");
  sylva::testing::TempDir dir;
  const Result r = run("odometry " + q(data("kitti00")) + " --out " + q(dir.file("o")));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = nlohmann::json::parse(run("info " + q(dir.file("o") + "/trajectory.tum") + " --json").out);
  EXPECT_EQ(t["poses"], 6);
  // The car drives forward ~0.7 m per frame (shared/data/README.md): 5 steps of 0.5-1.0 m.
  EXPECT_GT(t["path_length_m"].get<double>(), 2.5);
  EXPECT_LT(t["path_length_m"].get<double>(), 5.0);
}
