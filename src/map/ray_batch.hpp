#pragma once
// A batch of ray set-ups in structure-of-arrays form and the walks over it: scalar, and AVX2 and
// AVX-512 over 8 rays at a time (docs/DECISIONS.md "Map"). All mark the same voxels.
#include <cstddef>
#include <vector>

#include "ray_marks.hpp"
#include "sylva/map/simd.hpp"

namespace sylva::map::detail {

struct RayBatch {
  std::vector<double> t[3], dt[3], length;
  std::vector<int> k[3], e[3], step[3];

  std::size_t size() const { return length.size(); }
  void clear() {
    for (int a = 0; a < 3; ++a) t[a].clear(), dt[a].clear(), k[a].clear(), e[a].clear(), step[a].clear();
    length.clear();
  }
  void push(const RayStart& r) {
    for (int a = 0; a < 3; ++a) {
      t[a].push_back(r.t[a]), dt[a].push_back(r.dt[a]);
      k[a].push_back(r.k[a]), e[a].push_back(r.e[a]), step[a].push_back(r.step[a]);
    }
    length.push_back(r.length);
  }
  RayStart operator[](std::size_t i) const {
    RayStart r;
    for (int a = 0; a < 3; ++a) {
      r.t[a] = t[a][i], r.dt[a] = dt[a][i];
      r.k[a] = k[a][i], r.e[a] = e[a][i], r.step[a] = step[a][i];
    }
    r.length = length[i];
    return r;
  }
};

// Both return the number of voxels visited (as walk_ray counts them).
inline std::size_t walk_rays_scalar(BlockMarks& m, const RayBatch& b) {
  std::size_t steps = 0;
  for (std::size_t i = 0; i < b.size(); ++i) steps += std::size_t(walk_ray(m, b[i]));
  return steps;
}
// Need simd_supported(SimdPath::Avx512) and simd_supported(SimdPath::Avx2) respectively.
std::size_t walk_rays_avx512(BlockMarks& m, const RayBatch& b);
std::size_t walk_rays_avx2(BlockMarks& m, const RayBatch& b);

inline std::size_t walk_rays(BlockMarks& m, const RayBatch& b, SimdPath path) {
  switch (path) {
    case SimdPath::Avx512: return walk_rays_avx512(m, b);
    case SimdPath::Avx2: return walk_rays_avx2(m, b);
    case SimdPath::Scalar: break;
  }
  return walk_rays_scalar(m, b);
}

}  // namespace sylva::map::detail
