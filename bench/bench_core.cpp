// Core math costs: SE(3) exp/log/interpolation run per point when deskewing (D4.4 eq. 10, §3).
#include <benchmark/benchmark.h>

#include "sylva/core/lie.hpp"

using namespace sylva;

static void BM_SE3_Exp(benchmark::State& state) {
  Vector6d xi;
  xi << 0.3, -0.1, 0.05, 0.01, 0.02, 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SE3::exp(xi));
    xi[0] += 1e-9;
  }
}
BENCHMARK(BM_SE3_Exp);

static void BM_SE3_Log(benchmark::State& state) {
  Vector6d xi;
  xi << 0.3, -0.1, 0.05, 0.01, 0.02, 0.3;
  const SE3 T = SE3::exp(xi);
  for (auto _ : state) benchmark::DoNotOptimize(T.log());
}
BENCHMARK(BM_SE3_Log);

static void BM_SE3_Interpolate(benchmark::State& state) {
  Vector6d xi;
  xi << 1.0, 0.1, 0.0, 0.0, 0.0, 0.2;
  const SE3 T0, T1 = SE3::exp(xi);
  double a = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(interpolate(T0, T1, a));
    a = a > 1.0 ? 0.0 : a + 1e-3;
  }
}
BENCHMARK(BM_SE3_Interpolate);
