#pragma once
// Every known voxel of a map, byte for byte: key, occupancy log-odds (int16) and the bits of its
// traversability probability (0 where unscored), in the grid's order; two maps are the same map
// when their dumps are equal.
#include <cstring>
#include <tuple>
#include <vector>

#include "sylva/map/vdb_map.hpp"

namespace sylva::test {

using VoxelDump = std::vector<std::tuple<int, int, int, std::int16_t, std::uint64_t>>;

inline VoxelDump voxel_dump(const map::VdbMap& map) {
  VoxelDump d;
  map.for_each_known([&](const Eigen::Vector3i& k, std::int16_t l) {
    std::uint64_t bits = 0;
    if (const std::optional<double> p = map.traversability_probability(map.center(k))) std::memcpy(&bits, &*p, 8);
    d.emplace_back(k.x(), k.y(), k.z(), l, bits);
  });
  return d;
}

}  // namespace sylva::test
