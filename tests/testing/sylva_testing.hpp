#pragma once
// Shared helpers for tests: where the real data is, temp dirs, corrupting copies.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"

namespace sylva::testing {

// ../shared/data (or $SYLVA_DATA_DIR). Tests that need it call SYLVA_REQUIRE_DATA.
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("SYLVA_DATA_DIR")) return env;
  return SYLVA_SHARED_DATA;
}

inline std::filesystem::path data(const std::string& rel) { return data_dir() / rel; }

// Skips (with the path in the message) when a real data file is absent: never a silent pass.
#define SYLVA_REQUIRE_DATA(rel)                                                        \
  do {                                                                                 \
    if (!std::filesystem::exists(::sylva::testing::data(rel)))                         \
      GTEST_SKIP() << "shared data not found: " << ::sylva::testing::data(rel);        \
  } while (0)

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("sylva-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

inline void spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A copy of `src` cut to its first `keep` bytes.
inline std::string truncated_copy(const std::filesystem::path& src, std::size_t keep, const TempDir& dir,
                                  const std::string& name) {
  std::string bytes = slurp(src);
  bytes.resize(std::min(keep, bytes.size()));
  const std::string out = dir.file(name);
  spit(out, bytes);
  return out;
}

// The message of the sylva::Error that fn throws, or "no error".
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const sylva::Error& e) {
    return e.message();
  }
  return "no error";
}

#ifdef SYLVA_BINARY
// Runs `sylva --quiet ARGS`, stdout and stderr to DIR/log; the exit status (-1 if it did not exit).
inline int sylva_cli(const std::string& args, const TempDir& dir) {
  const std::string cmd = std::string(SYLVA_BINARY) + " --quiet " + args + " >" + dir.file("log") + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

}  // namespace sylva::testing
