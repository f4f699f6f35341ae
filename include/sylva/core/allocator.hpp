#pragma once

namespace sylva {

// Keeps freed scan-sized buffers in the heap instead of returning them to the OS.
// A fresh page costs ~6 us to fault in on our 2-core VMs (shared/docs/performance-notes.md):
// reading a 131k-point PLY spent 35 of its 39 ms in page faults. Call once at start-up
// (the CLI and the benchmarks do); RSS then stays at the working set's peak.
void keep_freed_memory_in_heap();
// Hands the heap's free pages back to the OS (glibc malloc_trim, every arena; a no-op elsewhere).
// For a rare, large release that the process will not reuse soon, such as the map's window
// dropping tiles (issue 22): without it RSS stays at the peak of the window's contents.
void return_freed_memory();

}  // namespace sylva
