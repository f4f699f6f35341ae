#include "sylva/learning/coord_hash.hpp"

#include <bit>

namespace sylva::learning {

void CoordHash::reset(std::size_t expected) {
  const std::size_t cap = std::bit_ceil(std::max<std::size_t>(16, 2 * expected));
  keys_.assign(cap, kEmpty);  // keeps the capacity of an earlier scan (no page faults)
  rows_.assign(cap, -1);
  mask_ = cap - 1;
  shift_ = 64 - std::countr_zero(cap);
}

std::int32_t CoordHash::insert(std::uint64_t key, std::int32_t row) {
  std::size_t h = slot(key);
  while (true) {
    if (keys_[h] == key) return rows_[h];
    if (keys_[h] == kEmpty) {
      keys_[h] = key;
      rows_[h] = row;
      return row;
    }
    h = (h + 1) & mask_;
  }
}

}  // namespace sylva::learning
