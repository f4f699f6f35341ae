#include <filesystem>

#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva_testing.hpp"

using namespace sylva;
namespace fs = std::filesystem;

TEST(FileUtil, AtomicWriteReplacesAndLeavesNoTemp) {
  sylva::testing::TempDir dir;
  const std::string path = dir.file("out.txt");
  write_file_atomic(path, "first");
  write_file_atomic(path, "second");
  EXPECT_EQ(read_file(path), "second");
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++n;
  EXPECT_EQ(n, 1u);
}

TEST(FileUtil, FailedWriteKeepsPreviousFile) {
  sylva::testing::TempDir dir;
  const std::string path = dir.file("out.txt");
  write_file_atomic(path, "good");
  EXPECT_THROW(write_file_atomic(path,
                                 [](std::ostream& os) {
                                   os << "half";
                                   throw Error("interrupted");
                                 }),
               Error);
  EXPECT_EQ(read_file(path), "good");
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++n;
  EXPECT_EQ(n, 1u);
}

TEST(FileUtil, ErrorsNameThePath) {
  sylva::testing::TempDir dir;
  try {
    read_file(dir.file("nope.bin"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context(), dir.file("nope.bin"));
  }
  EXPECT_THROW(read_file(dir.path().string()), Error);
  EXPECT_THROW(write_file_atomic(dir.file("no/such/dir/x"), "x"), Error);
}
