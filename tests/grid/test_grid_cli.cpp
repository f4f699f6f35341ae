// `sylva grid` end to end on a short simulated sequence with camera (issue 9 acceptance): the
// layers, the recorded map and the report.json keys, with labels and with camera semantics.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "sylva_testing.hpp"

using sylva::testing::sylva_cli;

TEST(GridCli, WritesLayersAndReport) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq");
  ASSERT_EQ(sylva_cli("simulate --preset ugv-trail --frames 6 --seed 4 --camera --out " + seq, dir), 0);
  for (const std::string semantics : {"labels", "camera"}) {
    const std::string out = dir.file(semantics);
    ASSERT_EQ(sylva_cli("grid " + seq + " --out " + out + " --poses gt --semantics " + semantics, dir), 0)
        << sylva::testing::slurp(dir.file("log"));
    const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
    EXPECT_EQ(r["frames"], 6);
    EXPECT_EQ(r["semantics"], semantics);
    for (const char* k : {"false_obstacle_percent", "obstacle_recall", "steep_cells_standard", "steep_cells_merged"})
      EXPECT_TRUE(r["grid"].contains(k)) << k;
    EXPECT_TRUE(r["timing_ms"]["grid"].contains("p95"));
    EXPECT_GT(r["hz"].get<double>(), 0.0);
    EXPECT_GT(r["grid"]["true_obstacle_cells"].get<int>(), 0);
    EXPECT_LE(r["grid"]["false_obstacle_percent"].get<double>(), 5.0);
    for (const char* f : {"layers/merged.npy", "layers/merged.png", "layers/obstacle.npy", "layers/ground.npy",
                          "layers/slope_elevation.npy", "map/merged.npy", "map/evaluation.png"})
      EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
    if (semantics == std::string("camera")) {
      EXPECT_GT(r["fusion"]["projected_points"].get<int>(), 1000);
    }
  }
  // Errors: one line, exit 1 for a runtime error, 2 for usage.
  EXPECT_EQ(sylva_cli("grid " + dir.file("nothing") + " --out " + dir.file("x"), dir), 1);
  EXPECT_EQ(sylva::testing::slurp(dir.file("log")).rfind("sylva: error: ", 0), 0u);
  EXPECT_EQ(sylva_cli("grid " + seq + " --out " + dir.file("x") + " --semantics paint", dir), 2);
}
