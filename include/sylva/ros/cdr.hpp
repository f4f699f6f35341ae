#pragma once
// CDR (XCDR1, "plain CDR") as ROS 2 serialises messages: a 4-byte encapsulation header
// (0x00 0x00 big endian, 0x00 0x01 little endian, then 2 option bytes), then fields
// aligned to their own size (at most 8) relative to the byte after that header.
// Reading is bounds-checked: a short or lying message is a sylva::Error, never a read past it.
#include <cstdint>
#include <string>
#include <string_view>

#include "sylva/io/byte_reader.hpp"

namespace sylva::ros {

class CdrReader {
 public:
  // Throws unless `data` starts with a CDR_BE/CDR_LE (or PL_CDR) encapsulation header.
  CdrReader(std::string_view data, std::string context);

  io::Endian endian() const { return endian_; }
  std::size_t offset() const { return pos_; }  // from the start of the body (after the header)
  std::size_t remaining() const { return body_.size() - pos_; }

  void align(std::size_t n);
  template <class T>
  T read() {
    align(sizeof(T));
    check(sizeof(T), "field");
    const T v = io::ByteReader::load<T>(body_.data() + pos_, endian_);
    pos_ += sizeof(T);
    return v;
  }
  bool boolean() { return read<std::uint8_t>() != 0; }
  std::string string();
  // Length of a sequence whose elements take at least `min_element_size` bytes each:
  // a length that cannot fit in what is left is an error before anyone allocates for it.
  std::uint32_t sequence_length(std::size_t min_element_size);
  // n raw bytes (a uint8[] payload) without copying.
  std::string_view bytes(std::size_t n);
  template <class T, std::size_t N>
  void array(T (&out)[N]) {
    for (auto& v : out) v = read<T>();
  }

 private:
  void check(std::size_t n, const char* what) const;
  std::string_view body_;
  std::size_t pos_ = 0;
  io::Endian endian_ = io::Endian::Little;
  std::string context_;
};

// Writes little-endian CDR (what ROS 2 on x86/ARM publishes).
class CdrWriter {
 public:
  CdrWriter();
  void align(std::size_t n);
  template <class T>
  void write(T v) {
    align(sizeof(T));
    io::append(out_, v, io::Endian::Little);
  }
  void boolean(bool v) { write<std::uint8_t>(v ? 1 : 0); }
  void string(std::string_view s);
  void sequence_length(std::size_t n);
  void bytes(std::string_view b) { out_.append(b); }
  template <class T, std::size_t N>
  void array(const T (&v)[N]) {
    for (const auto& x : v) write<T>(x);
  }
  std::size_t body_size() const { return out_.size() - 4; }
  std::string take() { return std::move(out_); }
  std::string& buffer() { return out_; }

 private:
  std::string out_;
};

}  // namespace sylva::ros
