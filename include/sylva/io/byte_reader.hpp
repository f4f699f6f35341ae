#pragma once
// Bounds-checked reads from an in-memory file. Every binary reader goes through
// this so a truncated or lying file becomes a sylva::Error, never a read past
// the buffer (fuzz-friendly).
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "sylva/core/error.hpp"

namespace sylva::io {

enum class Endian { Little, Big };

class ByteReader {
 public:
  ByteReader(std::string_view data, std::string source) : data_(data), source_(std::move(source)) {}

  std::size_t size() const { return data_.size(); }
  const std::string& source() const { return source_; }
  std::string_view data() const { return data_; }

  // Throws unless [offset, offset + n) lies inside the data.
  void require(std::size_t offset, std::size_t n, const char* what) const {
    if (offset > data_.size() || n > data_.size() - offset)
      throw Error(std::string("file is truncated: ") + what + " needs " + std::to_string(n) + " bytes at offset " +
                      std::to_string(offset) + ", file has " + std::to_string(data_.size()),
                  source_);
  }

  template <class T>
  T read(std::size_t offset, Endian e = Endian::Little, const char* what = "field") const {
    static_assert(std::is_trivially_copyable_v<T>);
    require(offset, sizeof(T), what);
    return load<T>(data_.data() + offset, e);
  }

  std::string_view bytes(std::size_t offset, std::size_t n, const char* what = "data") const {
    require(offset, n, what);
    return data_.substr(offset, n);
  }

  // Unchecked load for hot loops after one require() over the whole block.
  template <class T>
  static T load(const char* p, Endian e) {
    T v;
    if constexpr (sizeof(T) == 1) {
      std::memcpy(&v, p, 1);
    } else {
      char buf[sizeof(T)];
      std::memcpy(buf, p, sizeof(T));
      const bool swap = (e == Endian::Little) != (std::endian::native == std::endian::little);
      if (swap)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(buf[i], buf[sizeof(T) - 1 - i]);
      std::memcpy(&v, buf, sizeof(T));
    }
    return v;
  }

 private:
  std::string_view data_;
  std::string source_;
};

// Appends v to out in the given byte order (writers).
template <class T>
void append(std::string& out, T v, Endian e = Endian::Little) {
  static_assert(std::is_trivially_copyable_v<T>);
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));
  const bool swap = (e == Endian::Little) != (std::endian::native == std::endian::little);
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(buf[i], buf[sizeof(T) - 1 - i]);
  out.append(buf, sizeof(T));
}

}  // namespace sylva::io
