#include "kernel_map.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

namespace sylva::learning {

void make_level(const std::vector<int>& coords, Level& level, std::vector<std::int32_t>* row_of_input) {
  const std::size_t n = coords.size() / 3;
  level.coords.clear();
  level.table.reset(n);
  if (row_of_input) row_of_input->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int* c = &coords[3 * i];
    const std::int32_t row = level.table.insert(pack_key(c[0], c[1], c[2]), level.size());
    if (row == level.size()) level.coords.insert(level.coords.end(), c, c + 3);
    if (row_of_input) (*row_of_input)[i] = row;
  }
}

Level make_level(const std::vector<int>& coords, std::vector<std::int32_t>* row_of_input) {
  Level level;
  make_level(coords, level, row_of_input);
  return level;
}

void submanifold_map(const Level& level, KernelMap& m) {
  m.n_in = m.n_out = level.size();
  m.K = 27;
  m.symmetric = true;
  m.nbr_t.clear();
  m.nbr.assign(std::size_t(m.n_out) * 27, -1);
  // Query 13 offsets and fill their mirrors: i feeds o through k iff o feeds i through 26 - k
  // (docs/performance-notes.md). Each mirror element has one writer, so the fill is race-free.
  tbb::parallel_for(tbb::blocked_range<int>(0, m.n_out, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int o = r.begin(); o < r.end(); ++o) {
      const int* c = &level.coords[3 * std::size_t(o)];
      std::int32_t* row = &m.nbr[std::size_t(o) * 27];
      std::uint64_t keys[13];
      for (int k = 0; k < 13; ++k) {  // issue the 13 cache misses together, then probe
        keys[k] = pack_key(c[0] + k / 9 - 1, c[1] + (k / 3) % 3 - 1, c[2] + k % 3 - 1);
        level.table.prefetch(keys[k]);
      }
      for (int k = 0; k < 13; ++k) {
        const std::int32_t i = level.table.find(keys[k]);
        if (i < 0) continue;
        row[k] = i;
        m.nbr[std::size_t(i) * 27 + 26 - k] = o;
      }
      row[13] = o;
    }
  });
}

KernelMap submanifold_map(const Level& level) {
  KernelMap m;
  submanifold_map(level, m);
  return m;
}

void downsample_map(const Level& fine, Level& coarse, KernelMap& m, std::vector<int>& half,
                    std::vector<std::int32_t>& parent) {
  half.resize(fine.coords.size());
  for (std::size_t j = 0; j < half.size(); ++j) half[j] = floor_half(fine.coords[j]);
  make_level(half, coarse, &parent);
  m.n_in = fine.size();
  m.n_out = coarse.size();
  m.K = 8;
  m.symmetric = false;
  m.nbr.assign(std::size_t(m.n_out) * 8, -1);
  m.nbr_t.assign(std::size_t(m.n_in) * 8, -1);
  for (int i = 0; i < m.n_in; ++i) {
    const int* c = &fine.coords[3 * std::size_t(i)];
    const int k = (c[0] & 1) * 4 + (c[1] & 1) * 2 + (c[2] & 1);
    m.nbr[std::size_t(parent[i]) * 8 + k] = i;
    m.nbr_t[std::size_t(i) * 8 + k] = parent[i];
  }
}

KernelMap downsample_map(const Level& fine, Level* coarse) {
  KernelMap m;
  std::vector<int> half;
  std::vector<std::int32_t> parent;
  downsample_map(fine, *coarse, m, half, parent);
  return m;
}

void build_pyramid(Level& level0, int num_levels, Pyramid& p) {
  p.levels.resize(num_levels);
  p.sub.resize(num_levels);
  p.down.resize(std::max(0, num_levels - 1));
  std::swap(p.levels[0], level0);
  // The down maps are serial hash inserts; the submanifold map of the finest level (the largest)
  // runs beside them.
  tbb::parallel_invoke([&] { submanifold_map(p.levels[0], p.sub[0]); },
                       [&] {
                         for (int l = 0; l + 1 < num_levels; ++l)
                           downsample_map(p.levels[l], p.levels[l + 1], p.down[l], p.scratch_coords, p.scratch_rows);
                       });
  for (int l = 1; l < num_levels; ++l) submanifold_map(p.levels[l], p.sub[l]);
}

Pyramid build_pyramid(const std::vector<int>& coords0, int num_levels) {
  Pyramid p;
  Level level0 = make_level(coords0, nullptr);
  build_pyramid(level0, num_levels, p);
  return p;
}

}  // namespace sylva::learning
