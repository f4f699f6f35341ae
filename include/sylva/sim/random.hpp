#pragma once
// The simulator's one random number generator. std::mt19937_64 is specified
// bit-exactly by the standard, its distributions are not (libstdc++ and libc++
// differ), so uniform/normal/poisson are written here: same seed, same world,
// same noise, on every standard library.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace sylva::sim {

// A well-mixed 64-bit hash, for deriving independent seeds from keys.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Seed of an independent stream `key` under `seed` (per component, per column, per frame).
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t key) {
  return splitmix64(splitmix64(seed) ^ splitmix64(key + 1000));
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  Rng(std::uint64_t seed, std::uint64_t stream) : g_(stream_seed(seed, stream)) {}

  double uniform() { return double(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  bool coin() { return (g_() >> 63) != 0; }
  int integer(int lo, int hi) {  // inclusive
    return lo + int(std::min<double>(std::floor(uniform() * double(hi - lo + 1)), double(hi - lo)));
  }
  double normal() {  // Box-Muller; the second value of each pair is kept for the next call
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform(), u2 = uniform();  // u1 in (0, 1]: log stays finite
    const double r = std::sqrt(-2.0 * std::log(u1));
    constexpr double kTwoPi = 6.283185307179586;
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return r * std::cos(kTwoPi * u2);
  }
  Eigen::Vector3d normal3(double std_dev) { return std_dev * Eigen::Vector3d(normal(), normal(), normal()); }
  int poisson(double lambda) {
    if (lambda <= 0) return 0;
    if (lambda > 30) return std::max(0, int(std::lround(lambda + std::sqrt(lambda) * normal())));
    const double L = std::exp(-lambda);
    int k = 0;
    for (double p = uniform(); p > L; p *= uniform()) ++k;
    return k;
  }
  Eigen::Vector3d unit_vector() {
    const double z = uniform(-1.0, 1.0), phi = uniform(0.0, 6.283185307179586);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }

 private:
  std::mt19937_64 g_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace sylva::sim
