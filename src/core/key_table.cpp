#include "sylva/core/key_table.hpp"

#include <algorithm>
#include <bit>
#include <utility>

namespace sylva {

void KeyTable::reset(std::size_t expected) {
  const std::size_t cap = std::bit_ceil(std::max<std::size_t>(16, 2 * expected));
  keys_.assign(cap, kEmpty);  // keeps the capacity of an earlier scan (no page faults)
  values_.assign(cap, -1);
  mask_ = cap - 1;
  shift_ = 64 - std::countr_zero(cap);
  size_ = 0;
}

std::int32_t KeyTable::insert(std::uint64_t key, std::int32_t value) {
  for (std::size_t h = slot(key);; h = (h + 1) & mask_) {
    if (keys_[h] == key) return values_[h];
    if (keys_[h] != kEmpty) continue;
    if (2 * (size_ + 1) > keys_.size()) {  // load above 1/2: double, then probe again
      grow();
      return insert(key, value);
    }
    keys_[h] = key;
    values_[h] = value;
    ++size_;
    return value;
  }
}

void KeyTable::grow() {
  std::vector<std::uint64_t> keys = std::move(keys_);
  std::vector<std::int32_t> values = std::move(values_);
  reset(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i] != kEmpty) insert(keys[i], values[i]);
}

}  // namespace sylva
