#pragma once
// Open-addressing hash from integer voxel coordinates to row indices (D4.4 §3 sparse tensors):
// linear probing over a power-of-two table; ~2x faster than std::unordered_map for kernel maps
// (docs/performance-notes.md). Coordinates must lie in [-2^20, 2^20).
#include <cstdint>
#include <vector>

namespace sylva::learning {

inline std::uint64_t pack_coord(int x, int y, int z) {
  constexpr std::uint64_t off = 1u << 20, mask = (1u << 21) - 1;
  return ((std::uint64_t(x + off) & mask) << 42) | ((std::uint64_t(y + off) & mask) << 21) |
         (std::uint64_t(z + off) & mask);
}

class CoordHash {
 public:
  explicit CoordHash(std::size_t expected = 0) { reset(expected); }
  void reset(std::size_t expected);
  // Row of `key`, inserting `row` if absent (returns the existing row if present).
  std::int32_t insert(std::uint64_t key, std::int32_t row);
  // Row of `key`, -1 if absent.
  std::int32_t find(std::uint64_t key) const {
    std::size_t h = slot(key);
    while (true) {
      const std::uint64_t k = keys_[h];
      if (k == key) return rows_[h];
      if (k == kEmpty) return -1;
      h = (h + 1) & mask_;
    }
  }
  // Brings the key's first probe into cache (kernel maps look up 13 neighbours at a time).
  void prefetch(std::uint64_t key) const { __builtin_prefetch(&keys_[slot(key)]); }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  std::size_t slot(std::uint64_t key) const { return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_; }
  // Keys apart from rows: most kernel-map lookups miss and touch only the (smaller) key array.
  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> rows_;
  std::size_t mask_ = 0;
  int shift_ = 0;
};

}  // namespace sylva::learning
