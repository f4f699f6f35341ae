#pragma once
// Settings of the occupancy + traversability map (D4.4 §4), defaults as OctoMap's.
#include "sylva/core/log_odds.hpp"

namespace sylva::map {

// Rolling window (issue 22): only the tiles within `radius` of the sensor stay in memory. A tile
// is 128^3 voxels (one level-1 internal node of the VDB tree: 12.8 m at 0.1 m); one whose nearest
// point lies farther away goes to a .vdb file on disk and is read back before a ray reaches it
// again, so the map on disk plus memory equals the unbounded map (docs/DECISIONS.md "Map").
// 0: off, the whole map in memory (the default: short runs write map.vdb as before).
struct MapWindowConfig {
  double radius = 0.0;  // m; 0 or at least max_range (rays reach max_range: no tile thrashing)

  template <class V>
  void visit(V& v) { v("radius", radius); }
};

struct MapConfig {
  double voxel_size = 0.1;  // m; 0.05 works too (memory grows ~8x)
  double max_range = 30.0;  // m; longer rays carve free space up to here and add no hit (OctoMap)
  double min_range = 0.0;   // m; closer points are dropped (sensor body, noise)
  // Occupancy (D4.4 §4.2): log-odds of the hit/miss probabilities and clamps, OctoMap defaults.
  double prob_hit = 0.7, prob_miss = 0.4;
  double clamp_min = 0.12, clamp_max = 0.97;
  // Traversability (D4.4 §4.1): per-point scores s in [0, 1] become logits log(s / (1 - s))
  // with s clamped to [1 - score_clamp, score_clamp] so that s = 0 or 1 stays finite.
  double score_clamp = 0.99;
  // How the map is held in memory, not what it is: not written into .vdb files.
  MapWindowConfig window;

  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size); v("max_range", max_range); v("min_range", min_range);
    v("prob_hit", prob_hit); v("prob_miss", prob_miss); v("clamp_min", clamp_min); v("clamp_max", clamp_max);
    v("score_clamp", score_clamp); v("window", window);
  }
};

}  // namespace sylva::map
