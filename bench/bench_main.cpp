#include <cstdlib>

#include <benchmark/benchmark.h>

#include "sylva/core/allocator.hpp"

// Measures the way the CLI runs (sylva/core/allocator.hpp);
// SYLVA_BENCH_DEFAULT_MALLOC=1 measures with glibc's defaults instead.
int main(int argc, char** argv) {
  if (!std::getenv("SYLVA_BENCH_DEFAULT_MALLOC")) sylva::keep_freed_memory_in_heap();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
