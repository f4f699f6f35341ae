// `sylva train` end to end on a tiny simulated set (issue 5 acceptance: a few iterations, the loss
// decreases; checkpoint/resume), then `sylva classify` writing scores and report.json.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sylva/io/sequence.hpp"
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
