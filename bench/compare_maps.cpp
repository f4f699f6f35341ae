// Two sylva maps voxel for voxel (issue 22: a windowed run's tiles against an unbounded run's
// map.vdb). Each argument is a map.vdb or a directory of tiles (map_tiles/). Prints the counts and
//   maps_identical=<0|1> known=<voxels> differ=<voxels>
// where identical means the same known voxels with the same occupancy log-odds (int16) and the
// same traversability (bit for bit, or unscored in both).
#include <cstdio>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/map/vdb_map.hpp"

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: sylva_compare_maps A B (map.vdb or a tile directory each)\n"), 2;
  try {
    const sylva::map::VdbMap a = sylva::map::VdbMap::load(argv[1]), b = sylva::map::VdbMap::load(argv[2]);
    std::size_t known = 0, differ = 0;
    a.for_each_known([&](const Eigen::Vector3i& k, std::int16_t l) {
      ++known;
      const Eigen::Vector3d c = a.center(k);
      differ += b.occupancy_logodds_fixed(k) != l || b.traversability_probability(c) != a.traversability_probability(c);
    });
    const bool same = differ == 0 && a.num_known() == b.num_known() && a.config().voxel_size == b.config().voxel_size;
    std::printf("A: %zu known, %zu occupied, %.1f MB; B: %zu known, %zu occupied, %.1f MB\n", a.num_known(),
                a.num_occupied(), a.memory_mb(), b.num_known(), b.num_occupied(), b.memory_mb());
    std::printf("maps_identical=%d known=%zu differ=%zu\n", int(same), known, differ);
    return same ? 0 : 1;
  } catch (const sylva::Error& e) {
    std::fprintf(stderr, "sylva_compare_maps: error: %s\n", e.message().c_str());
    return 2;
  }
}
