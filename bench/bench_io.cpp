// Reader throughput on the real shared files (skipped when ../shared/data is absent).
#include <filesystem>

#include <benchmark/benchmark.h>

#include "sylva/io/kitti.hpp"
#include "sylva/io/las.hpp"
#include "sylva/io/pcd.hpp"
#include "sylva/io/ply.hpp"

using namespace sylva::io;

namespace {
std::string data(const char* rel) { return std::string(SYLVA_SHARED_DATA) + "/" + rel; }

template <class Fn>
void bench_reader(benchmark::State& state, const std::string& path, Fn&& read) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path).c_str());
    return;
  }
  std::size_t points = 0;
  for (auto _ : state) {
    const CloudFile f = read(path);
    points = f.cloud.size();
    benchmark::DoNotOptimize(f.cloud.xyz.data());
  }
  state.counters["points"] = double(points);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(path));
}
}  // namespace

static void BM_ReadKittiBin(benchmark::State& s) {
  bench_reader(s, data("kitti00/velodyne/000000.bin"), [](const std::string& p) { return read_kitti_bin(p); });
}
BENCHMARK(BM_ReadKittiBin)->Unit(benchmark::kMillisecond);

static void BM_ReadPlyRellis(benchmark::State& s) {
  bench_reader(s, data("rellis3d/frame000104-1581624663_170.ply"), [](const std::string& p) { return read_ply(p); });
}
BENCHMARK(BM_ReadPlyRellis)->Unit(benchmark::kMillisecond);

static void BM_ReadLasPine(benchmark::State& s) {
  bench_reader(s, data("forest/TreeLS_pine_plot.las"), [](const std::string& p) { return read_las(p); });
}
BENCHMARK(BM_ReadLasPine)->Unit(benchmark::kMillisecond);

static void BM_WriteReadPcdBinary(benchmark::State& s) {
  const std::string src = data("rellis3d/frame000104-1581624663_170.ply");
  if (!std::filesystem::exists(src)) {
    s.SkipWithError("shared data not found");
    return;
  }
  const auto cloud = read_ply(src).cloud;
  const std::string tmp = (std::filesystem::temp_directory_path() / "sylva_bench.pcd").string();
  for (auto _ : s) {
    write_pcd(tmp, cloud);
    benchmark::DoNotOptimize(read_pcd(tmp).cloud.size());
  }
  std::filesystem::remove(tmp);
  s.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_WriteReadPcdBinary)->Unit(benchmark::kMillisecond);
