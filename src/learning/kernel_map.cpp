#include "kernel_map.hpp"

#include <tbb/parallel_for.h>

namespace sylva::learning {

Level make_level(const std::vector<int>& coords, std::vector<std::int32_t>* row_of_input) {
  Level level;
  const std::size_t n = coords.size() / 3;
  level.table.reset(n);
  if (row_of_input) row_of_input->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int* c = &coords[3 * i];
    const std::int32_t row = level.table.insert(pack_coord(c[0], c[1], c[2]), level.size());
    if (row == level.size()) level.coords.insert(level.coords.end(), c, c + 3);
    if (row_of_input) (*row_of_input)[i] = row;
  }
  return level;
}

KernelMap submanifold_map(const Level& level) {
  KernelMap m;
  m.n_in = m.n_out = level.size();
  m.K = 27;
  m.nbr.assign(std::size_t(m.n_out) * 27, -1);
  tbb::parallel_for(tbb::blocked_range<int>(0, m.n_out, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int o = r.begin(); o < r.end(); ++o) {
      const int* c = &level.coords[3 * std::size_t(o)];
      std::int32_t* row = &m.nbr[std::size_t(o) * 27];
      // Centre is the voxel itself; the other 26 come in symmetric pairs (k, 26 - k).
      for (int k = 0; k < 13; ++k) {
        const int dx = k / 9 - 1, dy = (k / 3) % 3 - 1, dz = k % 3 - 1;
        row[k] = level.table.find(pack_coord(c[0] + dx, c[1] + dy, c[2] + dz));
      }
      row[13] = o;
      for (int k = 14; k < 27; ++k) {
        const int dx = k / 9 - 1, dy = (k / 3) % 3 - 1, dz = k % 3 - 1;
        row[k] = level.table.find(pack_coord(c[0] + dx, c[1] + dy, c[2] + dz));
      }
    }
  });
  // Submanifold maps are symmetric: i feeds o through k iff o feeds i through 26 - k.
  m.nbr_t.resize(m.nbr.size());
  for (std::size_t o = 0; o < std::size_t(m.n_out); ++o)
    for (int k = 0; k < 27; ++k) m.nbr_t[o * 27 + k] = m.nbr[o * 27 + 26 - k];
  return m;
}

KernelMap downsample_map(const Level& fine, Level* coarse) {
  std::vector<int> half(fine.coords.size());
  for (std::size_t j = 0; j < half.size(); ++j) half[j] = floor_half(fine.coords[j]);
  std::vector<std::int32_t> parent;
  *coarse = make_level(half, &parent);
  KernelMap m;
  m.n_in = fine.size();
  m.n_out = coarse->size();
  m.K = 8;
  m.nbr.assign(std::size_t(m.n_out) * 8, -1);
  m.nbr_t.assign(std::size_t(m.n_in) * 8, -1);
  for (int i = 0; i < m.n_in; ++i) {
    const int* c = &fine.coords[3 * std::size_t(i)];
    const int k = (c[0] & 1) * 4 + (c[1] & 1) * 2 + (c[2] & 1);
    m.nbr[std::size_t(parent[i]) * 8 + k] = i;
    m.nbr_t[std::size_t(i) * 8 + k] = parent[i];
  }
  return m;
}

Pyramid build_pyramid(const std::vector<int>& coords0, int num_levels) {
  Pyramid p;
  p.levels.resize(num_levels);
  p.levels[0] = make_level(coords0, nullptr);
  for (int l = 0; l + 1 < num_levels; ++l) p.down.push_back(downsample_map(p.levels[l], &p.levels[l + 1]));
  for (int l = 0; l < num_levels; ++l) p.sub.push_back(submanifold_map(p.levels[l]));
  return p;
}

}  // namespace sylva::learning
