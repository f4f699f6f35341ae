#pragma once
// The instruction-set paths of the map's ray walk and leaf updates (issue 22): AVX-512 (8 rays
// per instruction with mask registers), AVX2 (the same 8 rays in two 4-double halves: Intel Core
// since Haswell, AMD Zen), scalar (plain x86-64 with SSE2 leaf updates, or any other CPU). All
// three mark the same voxels with the same log-odds (tests/map: SimdPaths). The build targets
// plain x86-64; the paths are compiled per function and chosen at run time.
#include <optional>
#include <string>

namespace sylva::map {

enum class SimdPath { Scalar = 0, Avx2 = 1, Avx512 = 2 };  // ordered: a faster path is greater

const char* to_string(SimdPath p);
// "scalar", "avx2", "avx512"; nullopt for anything else.
std::optional<SimdPath> parse_simd_path(const std::string& name);
// Whether this CPU runs the path (scalar: always).
bool simd_supported(SimdPath p);
// The fastest path this CPU runs.
SimdPath best_simd_path();
// The path a new VdbMap uses: the environment variable SYLVA_SIMD (scalar | avx2 | avx512 |
// auto) where set, capped at best_simd_path(), else best_simd_path(). Throws sylva::Error on
// any other value, so that a typo never silently measures the wrong path.
SimdPath default_simd_path();

}  // namespace sylva::map
