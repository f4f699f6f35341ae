#pragma once
// One voxel key for every voxel grid in sylva (the odometry's local map, the network's sparse
// tensors, the VDB map, label transfer, the viewer's decimation, the evaluation): the integer cell
// floor(p / size) per axis, computed as floor(p * (1 / size)) as OctoMap computes it (the VDB map
// agrees with OctoMap voxel for voxel), and its packing into one 64-bit hash key.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace sylva {

using VoxelKey = Eigen::Vector3i;

// floor(c * inv_size): OctoMap's coordToKey without its offset.
inline int voxel_coordinate(double c, double inv_size) { return int(std::floor(inv_size * c)); }
inline VoxelKey voxel_key(const Eigen::Vector3d& p, double inv_size) {
  return {voxel_coordinate(p.x(), inv_size), voxel_coordinate(p.y(), inv_size), voxel_coordinate(p.z(), inv_size)};
}
// Corner (lowest point) and centre of a voxel.
inline Eigen::Vector3d voxel_corner(const VoxelKey& k, double size) { return k.cast<double>() * size; }
inline Eigen::Vector3d voxel_center(const VoxelKey& k, double size) {
  return (k.cast<double>() + Eigen::Vector3d::Constant(0.5)) * size;
}

// 21 bits per axis, offset by 2^20: keys must lie in [-2^20, 2^20) (+-100 km at 0.1 m voxels).
inline std::uint64_t pack_key(int x, int y, int z) {
  constexpr std::uint64_t off = 1u << 20, mask = (1u << 21) - 1;
  return ((std::uint64_t(x + off) & mask) << 42) | ((std::uint64_t(y + off) & mask) << 21) | (std::uint64_t(z + off) & mask);
}
inline std::uint64_t pack_key(const VoxelKey& k) { return pack_key(k.x(), k.y(), k.z()); }
inline VoxelKey unpack_key(std::uint64_t p) {
  constexpr std::int64_t off = 1 << 20, mask = (1 << 21) - 1;
  return {int(std::int64_t((p >> 42) & mask) - off), int(std::int64_t((p >> 21) & mask) - off), int(std::int64_t(p & mask) - off)};
}

// The 27 keys of a voxel and its neighbours, the voxel itself first (nearest-neighbour searches
// visit it first and skip neighbours that cannot hold a closer point).
inline constexpr int kNeighbourhood27[27][3] = {
    {0, 0, 0},   {-1, -1, -1}, {-1, -1, 0}, {-1, -1, 1}, {-1, 0, -1}, {-1, 0, 0}, {-1, 0, 1}, {-1, 1, -1}, {-1, 1, 0},
    {-1, 1, 1},  {0, -1, -1},  {0, -1, 0},  {0, -1, 1},  {0, 0, -1},  {0, 0, 1},  {0, 1, -1}, {0, 1, 0},   {0, 1, 1},
    {1, -1, -1}, {1, -1, 0},   {1, -1, 1},  {1, 0, -1},  {1, 0, 0},   {1, 0, 1},  {1, 1, -1}, {1, 1, 0},   {1, 1, 1}};

}  // namespace sylva
