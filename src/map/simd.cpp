// Run-time choice of the map's instruction-set path (sylva/map/simd.hpp).
#include "sylva/map/simd.hpp"

#include <algorithm>
#include <cstdlib>

#include "sylva/core/error.hpp"

namespace sylva::map {

const char* to_string(SimdPath p) {
  switch (p) {
    case SimdPath::Avx512: return "avx512";
    case SimdPath::Avx2: return "avx2";
    case SimdPath::Scalar: break;
  }
  return "scalar";
}

std::optional<SimdPath> parse_simd_path(const std::string& name) {
  for (SimdPath p : {SimdPath::Scalar, SimdPath::Avx2, SimdPath::Avx512})
    if (name == to_string(p)) return p;
  return std::nullopt;
}

bool simd_supported(SimdPath p) {
#if defined(__x86_64__)
  // BMI2 (pdep, shlx) comes with AVX2 on every CPU that has it (Haswell, Zen); checked anyway.
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2") &&
                           __builtin_cpu_supports("popcnt");
  static const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
  if (p == SimdPath::Avx512) return avx512;
  if (p == SimdPath::Avx2) return avx2;
#else
  if (p != SimdPath::Scalar) return false;
#endif
  return true;
}

SimdPath best_simd_path() {
  for (SimdPath p : {SimdPath::Avx512, SimdPath::Avx2})
    if (simd_supported(p)) return p;
  return SimdPath::Scalar;
}

SimdPath default_simd_path() {
  const char* env = std::getenv("SYLVA_SIMD");
  if (!env || !*env || std::string(env) == "auto") return best_simd_path();
  const std::optional<SimdPath> p = parse_simd_path(env);
  if (!p) throw Error("SYLVA_SIMD must be scalar, avx2, avx512 or auto", env);
  return std::min(*p, best_simd_path());
}

}  // namespace sylva::map
