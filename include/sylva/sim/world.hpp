#pragma once
// Procedural forest world (issue 3): terrain heightfield, trails, trees, shrubs,
// grass, rocks, deadwood, overhanging branches and an optional walking person.
// The world is plain data: primitives with a class each. sim::Scene turns it into
// an Embree scene; nothing here ray-casts.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/classes.hpp"
#include "sylva/core/lie.hpp"

namespace sylva::sim {

struct WorldConfig {
  std::uint64_t seed = 1;
  double size_m = 200.0;           // square tile, centred on the origin (x, y in [-size/2, size/2])
  double terrain_cell_m = 0.5;     // heightfield resolution
  double max_slope_deg = 30.0;     // steepest large-scale slope
  double relief_amplitude_m = 6.0; // large-scale height variation
  double micro_relief_m = 0.05;    // rough ground, std of small bumps
  double stems_per_ha = 600.0;     // 300-1500 realistic
  double dbh_min_m = 0.10, dbh_max_m = 0.60;
  double shrubs_per_ha = 400.0;
  double grass_cover = 0.35;       // fraction of the ground in grass patches
  double rocks_per_ha = 40.0;
  double deadwood_per_ha = 30.0;
  double trail_width_m = 3.0;      // the trail the platforms follow; kept free of stems
  double overhanging_branches_per_100m = 8.0;
  // Height over the trail that overhanging branches and their leaves keep free: the trail is cut
  // for the machine that drives it (presets: robot height + 0.1 m), so its path is traversable.
  double trail_clearance_m = 1.0;
  bool walking_person = false;
  // Open land (issue 20: the meadow world of the ugv-meadow preset, what RELLIS-3D shows): within
  // open_band_m of a trail (varying by +-8 m along it) only open_stems_per_ha of the stems stand,
  // a tree line beyond. 0: a closed forest (the default).
  double open_band_m = 0.0, open_stems_per_ha = 0.0;
  double grass_height_m = 0.5;  // mean blade height off the trail
  double grass_density = 1.0;   // scales the grass blade budget and the densest tuft spacing
  double grass_full_m = 15.0;   // full grass density within this distance of a trail, 35 % at +25 m
  // Issue 24's corridor (ugv-corridor preset): the main trail straight along +x from trail_start_m
  // inside the west edge, no crossing trail; trail_bank_m: the trail sunk that far below banks that
  // rise over 3 m beside it (a sunken forest road: the scene is the same all along it).
  bool straight_trail = false;
  double trail_start_m = 20.0;  // straight_trail only (a meandering trail starts 20 m in)
  double trail_bank_m = 0.0;

  template <class V>
  void visit(V& v) {
    v("seed", seed); v("size_m", size_m); v("terrain_cell_m", terrain_cell_m);
    v("max_slope_deg", max_slope_deg); v("relief_amplitude_m", relief_amplitude_m);
    v("micro_relief_m", micro_relief_m); v("stems_per_ha", stems_per_ha);
    v("dbh_min_m", dbh_min_m); v("dbh_max_m", dbh_max_m); v("shrubs_per_ha", shrubs_per_ha);
    v("grass_cover", grass_cover); v("rocks_per_ha", rocks_per_ha); v("deadwood_per_ha", deadwood_per_ha);
    v("trail_width_m", trail_width_m); v("overhanging_branches_per_100m", overhanging_branches_per_100m);
    v("trail_clearance_m", trail_clearance_m);
    v("walking_person", walking_person); v("open_band_m", open_band_m); v("open_stems_per_ha", open_stems_per_ha);
    v("grass_height_m", grass_height_m); v("grass_density", grass_density); v("grass_full_m", grass_full_m);
    v("straight_trail", straight_trail); v("trail_start_m", trail_start_m); v("trail_bank_m", trail_bank_m);
  }
};

// Primitives, world frame, metres. Each carries its SemanticClass id.
struct Cone {  // a capped cone segment p0 -> p1 with radii r0, r1 (stems, branches, logs, grass blades)
  Eigen::Vector3f p0, p1;
  float r0 = 0.f, r1 = 0.f;
  std::uint16_t label = 0;
};
struct Disc {  // an oriented disc (leaves, needle clusters, grass tufts)
  Eigen::Vector3f center, normal;
  float radius = 0.f;
  std::uint16_t label = 0;
};
struct Sphere {
  Eigen::Vector3f center;
  float radius = 0.f;
  std::uint16_t label = 0;
};
struct Mesh {  // triangles (rocks); one label per mesh
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::uint16_t label = 0;
};

struct Heightfield {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world x, y of sample (0, 0)
  double cell = 0.5;
  int nx = 0, ny = 0;
  std::vector<float> z;  // row-major, z[iy * nx + ix]
  // Bilinear height; clamps outside the grid.
  double height(double x, double y) const;
  // Unit normal from the bilinear gradient.
  Eigen::Vector3d normal(double x, double y) const;
};

struct TreeInfo {  // ground truth about each tree, for tests and evaluation
  Eigen::Vector3d base;
  double dbh = 0.0, height = 0.0, crown_base = 0.0;
};

// A person walking back and forth along a segment on the terrain.
struct WalkingPerson {
  Eigen::Vector2d a, b;  // walk between these points
  double speed = 1.2;    // m/s
  std::vector<Cone> body;  // in the person's frame: z up from the feet, facing +x
  SE3 pose_at(double t, const Heightfield& terrain) const;
};

struct World {
  WorldConfig config;
  Heightfield terrain;  // bare earth (class ground)
  std::vector<std::vector<Eigen::Vector2d>> trails;  // centre lines (x, y), the platforms' routes
  std::vector<Cone> cones;
  std::vector<Disc> discs;
  std::vector<Sphere> spheres;
  std::vector<Mesh> meshes;
  std::vector<TreeInfo> trees;
  std::vector<WalkingPerson> people;

  // Distance in the x-y plane to the nearest trail centre line.
  double trail_distance(double x, double y) const;
};

// Same config -> identical world (bit for bit).
World generate_world(const WorldConfig& config);

}  // namespace sylva::sim
