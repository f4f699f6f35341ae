#pragma once
// Shared by the libFuzzer targets (issue 12): a reader may throw sylva::Error on any bytes;
// anything else (another exception, a crash, a sanitizer report, a leak, a hang) is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "sylva/core/error.hpp"

namespace sylva::fuzz {

inline std::string_view bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs f; sylva::Error is the expected answer to bad bytes, any other exception aborts
// so libFuzzer reports it with the input.
template <class F>
void expect_sylva_error_only(F&& f) {
  try {
    f();
  } catch (const sylva::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: non-sylva exception: %s\n", e.what());
    std::abort();
  }
}

// For readers that only take a path (sqlite, pcap): the bytes in a per-process temp file.
class TempFile {
 public:
  explicit TempFile(std::string_view data, const std::string& ext) {
    // Not write_file_atomic: its fsync per input would make the fuzzer disk-bound.
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/dev/shm") + "/sylva_fuzz_" + std::to_string(::getpid()) + ext;
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f || std::fwrite(data.data(), 1, data.size(), f) != data.size()) std::abort();
    std::fclose(f);
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace sylva::fuzz
