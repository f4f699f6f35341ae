#include "sylva/ros/cdr.hpp"

#include "sylva/core/error.hpp"

namespace sylva::ros {

CdrReader::CdrReader(std::string_view data, std::string context) : context_(std::move(context)) {
  if (data.size() < 4) throw Error("CDR message shorter than its 4-byte header", context_);
  // Representation id: 0x0000 CDR_BE, 0x0001 CDR_LE, 0x0002 PL_CDR_BE, 0x0003 PL_CDR_LE.
  if (data[0] != 0 || static_cast<unsigned char>(data[1]) > 3)
    throw Error("not a CDR message (encapsulation " + std::to_string(static_cast<unsigned char>(data[0])) + "," +
                    std::to_string(static_cast<unsigned char>(data[1])) + ")",
                context_);
  endian_ = (data[1] & 1) ? io::Endian::Little : io::Endian::Big;
  body_ = data.substr(4);
}

void CdrReader::check(std::size_t n, const char* what) const {
  if (n > body_.size() - pos_)
    throw Error(std::string("CDR message truncated: ") + what + " needs " + std::to_string(n) + " bytes at offset " +
                    std::to_string(pos_ + 4) + ", message has " + std::to_string(body_.size() + 4),
                context_);
}

void CdrReader::align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  check(pad, "padding");
  pos_ += pad;
}

std::string CdrReader::string() {
  const std::uint32_t n = read<std::uint32_t>();  // includes the terminating NUL
  if (n == 0) return {};                          // some writers emit 0 for ""
  check(n, "string");
  std::string s(body_.data() + pos_, n - 1);
  pos_ += n;
  return s;
}

std::uint32_t CdrReader::sequence_length(std::size_t min_element_size) {
  const std::uint32_t n = read<std::uint32_t>();
  if (min_element_size > 0 && std::uint64_t(n) * min_element_size > remaining())
    throw Error("CDR sequence of " + std::to_string(n) + " elements does not fit in the " +
                    std::to_string(remaining()) + " bytes left",
                context_);
  return n;
}

std::string_view CdrReader::bytes(std::size_t n) {
  check(n, "byte array");
  const std::string_view v = body_.substr(pos_, n);
  pos_ += n;
  return v;
}

CdrWriter::CdrWriter() { out_.assign("\x00\x01\x00\x00", 4); }

void CdrWriter::align(std::size_t n) {
  const std::size_t pad = (n - body_size() % n) % n;
  out_.append(pad, '\0');
}

void CdrWriter::string(std::string_view s) {
  write<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
  out_.append(s);
  out_.push_back('\0');
}

void CdrWriter::sequence_length(std::size_t n) { write<std::uint32_t>(static_cast<std::uint32_t>(n)); }

}  // namespace sylva::ros
