// Reading throughput of a zstd MCAP bag of point clouds (issue 10: >= 200 MB/s).
// The bag holds the real OS1-128 scans of ../shared/data/ouster as Ouster-style
// PointCloud2 messages (x y z intensity t ring), repeated to 60 scans (~160 MB of messages).
#include <filesystem>

#include <benchmark/benchmark.h>

#include "sylva/core/allocator.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/ouster.hpp"
#include "sylva/ros/pointcloud2.hpp"

using namespace sylva;

namespace {

const std::string kPcap = std::string(SYLVA_SHARED_DATA) + "/ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap";

struct Bag {
  std::string path;
  std::size_t message_bytes = 0, scans = 0;
};

const Bag& bag() {
  static const Bag b = [] {
    Bag out;
    out.path = (std::filesystem::temp_directory_path() / "sylva_bench_ros.mcap").string();
    const auto meta = ros::read_ouster_metadata(ros::find_ouster_metadata(kPcap));
    const auto rec = ros::read_ouster_pcap(kPcap, meta);
    ros::McapWriter w(out.path);
    const auto ch = w.add_ros2_topic("/os_cloud_node/points", ros::PointCloud2::type);
    for (int k = 0; k < 60; ++k) {
      PointCloud c = rec.scans[std::size_t(k) % rec.scans.size()].cloud;
      c.stamp = 1000.0 + 0.1 * k;
      const std::string m = ros::encode(ros::to_point_cloud2(c, "os_sensor"));
      w.write(ch, std::uint64_t(c.stamp * 1e9), m);
      out.message_bytes += m.size();
      ++out.scans;
    }
    w.close();
    return out;
  }();
  return b;
}

bool have_data(benchmark::State& state) {
  if (std::filesystem::exists(kPcap)) return true;
  state.SkipWithError(("shared data not found: " + kPcap).c_str());
  return false;
}

}  // namespace

// Open (summary), decompress every chunk, hand out every message: bytes = message bytes.
static void BM_McapReadZstdPointClouds(benchmark::State& state) {
  if (!have_data(state)) return;
  const Bag& b = bag();
  std::size_t n = 0;
  for (auto _ : state) {
    const ros::McapReader r(b.path);
    r.read_messages({}, [&](const ros::McapChannel&, const ros::McapMessage& m) {
      benchmark::DoNotOptimize(m.data.data());
      ++n;
    });
  }
  state.SetBytesProcessed(std::int64_t(state.iterations() * b.message_bytes));
  state.counters["file_MB"] = double(std::filesystem::file_size(b.path)) / 1e6;
  state.counters["messages_MB"] = double(b.message_bytes) / 1e6;
  state.counters["scans/s"] = benchmark::Counter(double(b.scans), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_McapReadZstdPointClouds)->Unit(benchmark::kMillisecond);

// The same, plus CDR decoding and conversion of every cloud to sylva::PointCloud.
static void BM_McapReadZstdPointCloudsDecoded(benchmark::State& state) {
  if (!have_data(state)) return;
  const Bag& b = bag();
  for (auto _ : state) {
    const ros::McapReader r(b.path);
    r.read_messages({}, [&](const ros::McapChannel&, const ros::McapMessage& m) {
      const PointCloud c = ros::to_point_cloud(ros::decode<ros::PointCloud2>(m.data, "bench"), "bench");
      benchmark::DoNotOptimize(c.xyz.data());
    });
  }
  state.SetBytesProcessed(std::int64_t(state.iterations() * b.message_bytes));
  state.counters["scans/s"] = benchmark::Counter(double(b.scans), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_McapReadZstdPointCloudsDecoded)->Unit(benchmark::kMillisecond);

static void BM_McapWriteZstdPointClouds(benchmark::State& state) {
  if (!have_data(state)) return;
  const Bag& b = bag();
  std::vector<std::string> msgs;
  ros::McapReader(b.path).read_messages({}, [&](const ros::McapChannel&, const ros::McapMessage& m) {
    msgs.emplace_back(m.data);
  });
  const std::string out = b.path + ".w.mcap";
  for (auto _ : state) {
    ros::McapWriter w(out);
    const auto ch = w.add_ros2_topic("/points", ros::PointCloud2::type);
    for (std::size_t k = 0; k < msgs.size(); ++k) w.write(ch, k, msgs[k]);
    w.close();
  }
  std::filesystem::remove(out);
  state.SetBytesProcessed(std::int64_t(state.iterations() * b.message_bytes));
}
BENCHMARK(BM_McapWriteZstdPointClouds)->Unit(benchmark::kMillisecond);

// As the CLI does: freed chunk buffers stay in the heap (no page faults per chunk).
int main(int argc, char** argv) {
  sylva::keep_freed_memory_in_heap();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
