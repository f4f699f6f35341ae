#include "sylva/core/allocator.hpp"

#include <cstdlib>  // defines __GLIBC__ (via features.h) for the check below

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sylva {

void keep_freed_memory_in_heap() {
#if defined(__GLIBC__)
  // glibc caps the mmap threshold at 32 MiB on 64-bit; blocks below it come from the heap.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
#endif
}

void return_freed_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace sylva
