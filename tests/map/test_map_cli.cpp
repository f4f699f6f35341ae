// `sylva map` end to end on a short simulated sequence: the files and report.json keys of
// issue 6, and the map written to map.vdb loading back to the same voxels.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "sylva/io/ply.hpp"
#include "sylva/map/vdb_map.hpp"
#include "sylva_testing.hpp"

using sylva::testing::sylva_cli;

TEST(MapCli, WritesVdbPlyAndReport) {
  sylva::testing::TempDir dir;
  const std::string seq = dir.file("seq"), out = dir.file("out");
  ASSERT_EQ(sylva_cli("simulate --preset ugv-trail --frames 4 --seed 2 --out " + seq, dir), 0);
  ASSERT_EQ(sylva_cli("map " + seq + " --out " + out + " --poses gt", dir), 0) << sylva::testing::slurp(dir.file("log"));
  const nlohmann::json r = nlohmann::json::parse(sylva::testing::slurp(out + "/report.json"));
  EXPECT_EQ(r["frames"], 4);
  const auto& m = r["map"];
  EXPECT_GT(m["voxels_occupied"].get<std::size_t>(), 10000u);
  EXPECT_GE(m["voxel_traversability_accuracy"].get<double>(), 0.95);
  EXPECT_GT(m["memory_mb"].get<double>(), 1.0);
  EXPECT_TRUE(r["timing_ms"]["mapping"].contains("p95"));
  EXPECT_GT(r["peak_rss_mb"].get<double>(), 0.0);

  const sylva::map::VdbMap map = sylva::map::VdbMap::load(out + "/map.vdb");
  EXPECT_EQ(map.num_occupied(), m["voxels_occupied"].get<std::size_t>());
  EXPECT_EQ(map.num_known(), m["voxels_known"].get<std::size_t>());
  const sylva::PointCloud ply = sylva::io::read_ply(out + "/map.ply").cloud;
  EXPECT_EQ(ply.size(), map.num_occupied());
  ASSERT_NE(ply.extra("p_trav"), nullptr);
  ASSERT_NE(ply.extra("p_occ"), nullptr);
  for (double p : ply.extra("p_occ")->values) ASSERT_GT(p, 0.5);

  // Errors: one line, exit 1 for a runtime error, 2 for usage.
  EXPECT_EQ(sylva_cli("map " + dir.file("nothing") + " --out " + out, dir), 1);
  EXPECT_EQ(sylva::testing::slurp(dir.file("log")).rfind("sylva: error: ", 0), 0u);
  EXPECT_EQ(sylva_cli("map " + seq, dir), 2);
}
