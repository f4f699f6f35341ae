#include <malloc.h>

#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "sylva/core/allocator.hpp"

// A scan-sized block (8 MiB) must come from the heap, not a fresh mmap, and stay
// there after free: that is what saves the page faults (sylva/core/allocator.hpp).
TEST(Allocator, ScanSizedBlocksComeFromTheHeapAndStay) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer replaces glibc malloc; nothing to check";
#endif
  sylva::keep_freed_memory_in_heap();
  const std::size_t n = 8u << 20;
  {
    std::unique_ptr<char[]> block(new char[n]);
    std::memset(block.get(), 1, n);
    EXPECT_EQ(mallinfo2().hblks, 0u) << "8 MiB block was mmapped";
  }
  // Freed memory is kept: the arena still holds at least the block.
  EXPECT_GE(mallinfo2().arena, n);
}
