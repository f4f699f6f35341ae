// `sylva train` end to end on a tiny simulated set (issue 5 acceptance: a few iterations, the loss
// decreases; checkpoint/resume), then `sylva classify` writing scores and report.json.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sylva/io/cloud_io.hpp"
#include "sylva/io/sequence.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva_testing.hpp"

using sylva::testing::sylva_cli;

TEST(LearningCli, TrainLossDecreasesResumeAndClassify) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq"), val = dir.file("val"), out = dir.file("out"), cls = dir.file("cls");
  ASSERT_EQ(sylva_cli("simulate --preset ugv-trail --lidar vlp16 --frames 2 --seed 5 --out " + seq, dir), 0);
  ASSERT_EQ(sylva_cli("simulate --preset ugv-trail --lidar vlp16 --frames 1 --seed 6 --out " + val, dir), 0);
  {
    std::ofstream cfg(dir.file("cfg.yaml"));
    cfg << "train:\n  val_every: 30\n  val_scans: 1\n  dropout: 0.0\n  max_rotation: 0.0\n  flips: false\n";
  }
  const std::string common = "train --train " + seq + " --val " + val + " --out " + out + " --config " + dir.file("cfg.yaml");
  ASSERT_EQ(sylva_cli(common + " --iterations 60", dir), 0) << sylva::testing::slurp(dir.file("log"));
  const auto r = nlohmann::json::parse(sylva::testing::slurp(out + "/train_report.json"));
  EXPECT_EQ(r["iterations"], 60);
  EXPECT_LT(r["last_loss"].get<double>(), 0.9 * r["first_loss"].get<double>());
  EXPECT_TRUE(std::filesystem::exists(out + "/model.pt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoint.pt"));
  // Resume continues at iteration 60.
  ASSERT_EQ(sylva_cli(common + " --iterations 65 --resume", dir), 0) << sylva::testing::slurp(dir.file("log"));
  EXPECT_EQ(nlohmann::json::parse(sylva::testing::slurp(out + "/train_report.json"))["iterations"], 5);

  ASSERT_EQ(sylva_cli("classify " + val + " --model " + out + "/model.pt --out " + cls, dir), 0)
      << sylva::testing::slurp(dir.file("log"));
  const auto c = nlohmann::json::parse(sylva::testing::slurp(cls + "/report.json"));
  EXPECT_TRUE(c["classification"]["miou"].is_number());
  EXPECT_TRUE(c["traversability_accuracy"].is_number());
  const auto scan = sylva::io::read_sequence_scan(val, 0).cloud;
  EXPECT_EQ(std::filesystem::file_size(cls + "/scores/000000.bin"), scan.size() * sizeof(float));
}

TEST(LearningCli, SummaryPrintsParameterCount) {
  sylva::testing::TempDir dir;
  ASSERT_EQ(sylva_cli("train --summary", dir), 0);
  const std::string log = sylva::testing::slurp(dir.file("log"));
  const auto pos = log.find("total parameters: ");
  ASSERT_NE(pos, std::string::npos) << log;
  const long n = std::stol(log.substr(pos + 18));
  EXPECT_GT(n, 206000 * 0.85);
  EXPECT_LT(n, 206000 * 1.15);
}

TEST(LearningCli, MissingModelIsOneLineError) {
  sylva::testing::TempDir dir;
  EXPECT_EQ(sylva_cli("classify " + dir.file("nothing") + " --model " + dir.file("no.pt") + " --out " + dir.file("o"), dir), 1);
}

// D4.4 §3 label transfer on simulated data: an aggregate of the odd scans (true labels, moved to the
// world by the simulator's poses) labels all scans; on the even scans, which the aggregate never
// saw, the transferred labels must agree with the simulator's true per-scan labels.
TEST(LearningCli, LabelTransferAgreesWithTrueLabels) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq"), out = dir.file("lt");
  ASSERT_EQ(sylva_cli("simulate --preset ugv-trail --lidar vlp16 --frames 6 --seed 8 --out " + seq, dir), 0);
  const auto meta = sylva::io::read_sequence_meta(seq);
  const auto gt = sylva::io::read_tum(seq + "/gt/poses_imu.tum");
  const sylva::SE3 T_bl = sylva::io::from_pose_array(meta.lidar.T_base_lidar);
  sylva::PointCloud aggregate;
  for (int k = 1; k < meta.frames; k += 2) {
    const auto scan = sylva::io::read_sequence_scan(seq, k).cloud;
    const auto [t0, t1] = sylva::scan_time_span(scan);
    const auto w = sylva::odometry::world_scan(scan, T_bl, sylva::io::pose_at(gt, t0),
                                          sylva::io::pose_at(gt, t1), 0.0);
    aggregate.xyz.insert(aggregate.xyz.end(), w.points.begin(), w.points.end());
    aggregate.label.insert(aggregate.label.end(), w.labels.begin(), w.labels.end());
  }
  sylva::io::write_cloud(dir.file("aggregate.ply"), aggregate);
  ASSERT_EQ(sylva_cli("label-transfer " + dir.file("aggregate.ply") + " " + seq + " --out " + out + " --max-distance 0.2", dir), 0)
      << sylva::testing::slurp(dir.file("log"));
  std::uint64_t compared = 0, agree = 0;
  for (int k = 0; k < meta.frames; k += 2) {
    const auto scan = sylva::io::read_sequence_scan(seq, k).cloud;
    char name[32];
    std::snprintf(name, sizeof name, "/labels/%06d.bin", k);
    const std::string bytes = sylva::testing::slurp(out + name);
    ASSERT_EQ(bytes.size(), scan.size() * sizeof(std::uint16_t));
    const auto* l = reinterpret_cast<const std::uint16_t*>(bytes.data());
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (l[i] != 0 && scan.label[i] != 0) ++compared, agree += l[i] == scan.label[i];
  }
  const double agreement = double(agree) / double(compared);
  std::printf("label transfer onto unseen scans: %.4f agreement over %llu points\n", agreement,
              (unsigned long long)compared);
  EXPECT_GT(compared, 5000u);
  EXPECT_GT(agreement, 0.9);
  const auto rep = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  EXPECT_GT(rep["label_transfer"]["coverage"].get<double>(), 0.3);
  // A cloud without labels is one error line, not an empty labelling.
  sylva::PointCloud bare;
  bare.xyz = aggregate.xyz;
  sylva::io::write_cloud(dir.file("bare.ply"), bare);
  EXPECT_EQ(sylva_cli("label-transfer " + dir.file("bare.ply") + " " + seq + " --out " + dir.file("lt2"), dir), 1);
}
