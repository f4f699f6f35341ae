#pragma once
// The one hash table for voxel keys (core/voxel_key.hpp pack_key): open addressing with linear
// probing over a power-of-two table, keys apart from values so that a miss touches only the key
// array (most kernel-map lookups miss), load kept at most 1/2. ~2x faster than std::unordered_map
// for kernel maps and 5x for the odometry's local map (docs/performance-notes.md).
#include <cstdint>
#include <vector>

namespace sylva {

class KeyTable {
 public:
  explicit KeyTable(std::size_t expected = 0) { reset(expected); }
  // Empties the table, sized for `expected` keys (it grows beyond); keeps its memory.
  void reset(std::size_t expected);
  // The value of `key`, inserting `value` when absent.
  std::int32_t insert(std::uint64_t key, std::int32_t value);
  // The value of `key`, -1 when absent.
  std::int32_t find(std::uint64_t key) const {
    for (std::size_t h = slot(key);; h = (h + 1) & mask_) {
      const std::uint64_t k = keys_[h];
      if (k == key) return values_[h];
      if (k == kEmpty) return -1;
    }
  }
  // Brings the key's first probe into cache (kernel maps look up 13 neighbours at a time).
  void prefetch(std::uint64_t key) const { __builtin_prefetch(&keys_[slot(key)]); }
  std::size_t size() const { return size_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  std::size_t slot(std::uint64_t key) const { return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_; }
  void grow();

  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> values_;
  std::size_t mask_ = 0, size_ = 0;
  int shift_ = 0;
};

}  // namespace sylva
