// The map's rolling window (issue 22): a small window over simulated forest scans along a trail,
// out and back so that tiles leave memory and come back; the tiles on disk then hold exactly the
// unbounded map's voxels and log-odds, and memory stays at the window's size.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "sim_scans.hpp"
#include "sylva/core/error.hpp"
#include "sylva/map/vdb_map.hpp"
#include "voxel_dump.hpp"

namespace fs = std::filesystem;
namespace sm = sylva::map;

namespace {

// Stations every 2.5 m out to 85 m along the trail and back every 3.5 m.
std::vector<double> out_and_back() {
  std::vector<double> s;
  for (double d = 0.0; d <= 85.0; d += 2.5) s.push_back(d);
  for (double d = 83.0; d >= 0.0; d -= 3.5) s.push_back(d);
  return s;
}

const sylva::test::SimScans& scans() {
  static const sylva::test::SimScans s = [] {
    sylva::sim::WorldConfig w;
    w.size_m = 130.0;
    w.seed = 5;
    return sylva::test::trail_scans(w, "vlp16", out_and_back());
  }();
  return s;
}

sm::MapConfig small_window() {
  sm::MapConfig c;
  c.max_range = 12.0;  // tiles are 12.8 m: the window holds a few of them
  c.window.radius = 14.0;
  return c;
}

fs::path fresh_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(MapWindow, TilesOnDiskEqualTheUnboundedMap) {
  const sylva::test::SimScans& in = scans();
  sm::MapConfig unbounded_config = small_window();
  unbounded_config.window.radius = 0.0;
  sm::VdbMap unbounded(unbounded_config), windowed(small_window());
  ASSERT_TRUE(windowed.windowed());
  ASSERT_FALSE(unbounded.windowed());
  const fs::path dir = fresh_dir("sylva_test_map_window");
  double max_window_mb = 0.0;
  for (std::size_t s = 0; s < in.points.size(); ++s) {
    unbounded.integrate(in.points[s], in.origins[s], in.logits[s]);
    windowed.move_window(in.origins[s]);
    windowed.integrate(in.points[s], in.origins[s], in.logits[s]);
    max_window_mb = std::max(max_window_mb, windowed.memory_mb());
    // Halfway, the tiles so far go to the output directory; the run goes on from there.
    if (s == in.points.size() / 2) {
      EXPECT_GT(windowed.write_tiles(dir.string()), 0u);
    }
  }
  const std::size_t tiles = windowed.write_tiles(dir.string());
  const sm::VdbMap::WindowStats w = windowed.window_stats();
  EXPECT_EQ(w.tiles_on_disk, tiles);
  EXPECT_GT(w.tiles_read, 5u) << "the way back should read tiles from disk";
  EXPECT_GT(w.tiles_written, tiles);
  EXPECT_EQ(std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator())), tiles);
  const sm::VdbMap merged = sm::VdbMap::load(dir.string());
  const sylva::test::VoxelDump a = sylva::test::voxel_dump(unbounded), b = sylva::test::voxel_dump(merged);
  ASSERT_GT(a.size(), 500000u);
  EXPECT_TRUE(a == b) << a.size() << " voxels unbounded, " << b.size() << " in the tiles";
  // Each tile is a map file of its own; together they hold every voxel once.
  std::size_t known = 0;
  sm::VdbMap::for_each_tile(dir.string(), [&](const sm::VdbMap& t) { known += t.num_known(); });
  EXPECT_EQ(known, unbounded.num_known());
  EXPECT_LT(max_window_mb, 0.6 * unbounded.memory_mb()) << "the window should hold a part of the map";
  std::printf("window: %zu tiles (%zu written, %zu read), at most %.1f MB in memory; unbounded %.1f MB\n", tiles,
              w.tiles_written, w.tiles_read, max_window_mb, unbounded.memory_mb());
  fs::remove_all(dir);
}

TEST(MapWindow, ConfigAndFiles) {
  sm::MapConfig c = small_window();
  c.window.radius = 5.0;  // below max_range: tiles would thrash
  EXPECT_THROW(sm::VdbMap{c}, sylva::Error);
  c.window.radius = 0.0;
  EXPECT_FALSE(sm::VdbMap(c).windowed());
  EXPECT_THROW(sm::VdbMap(c).write_tiles("/tmp/x"), sylva::Error);
  // The window is not part of the map file: a windowed map's tile loads unwindowed.
  sm::VdbMap m(small_window());
  m.integrate({Eigen::Vector3d(1.05, 0.05, 0.05)}, Eigen::Vector3d(0.05, 0.05, 0.05));
  const fs::path dir = fresh_dir("sylva_test_map_window_files");
  EXPECT_EQ(m.write_tiles(dir.string()), 1u);
  EXPECT_EQ(m.num_known(), 11u);  // write_tiles keeps the window in memory
  const sm::VdbMap back = sm::VdbMap::load((dir / "tile_0_0_0.vdb").string());
  EXPECT_FALSE(back.windowed());
  EXPECT_EQ(back.num_known(), 11u);
  EXPECT_EQ(back.config().max_range, 12.0);
  // Far away, the tile leaves memory; the next ray through it reads it back first.
  m.move_window(Eigen::Vector3d(100.0, 0.0, 0.0));
  EXPECT_EQ(m.num_known(), 0u);
  m.integrate({Eigen::Vector3d(1.05, 0.05, 0.05)}, Eigen::Vector3d(0.05, 0.05, 0.05));
  EXPECT_EQ(m.num_known(), 11u);
  EXPECT_EQ(*m.occupancy_logodds_fixed(Eigen::Vector3i(10, 0, 0)), 2 * m.hit_update());
  const fs::path empty = fresh_dir("sylva_test_map_no_tiles");
  fs::create_directories(empty);
  EXPECT_THROW(sm::VdbMap::load(empty.string()), sylva::Error);
  fs::remove_all(dir);
  fs::remove_all(empty);
}
