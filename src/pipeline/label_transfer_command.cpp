#include <cstdio>
#include <filesystem>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/cloud_io.hpp"
#include "sylva/learning/label_transfer.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/pipeline/observers.hpp"
#include "sylva/pipeline/odometry_stage.hpp"
#include "sylva/pipeline/runner.hpp"
#include "sylva/pipeline/system.hpp"

namespace sylva::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Counts what was transferred, and how much of it agrees with the scans' own labels.
struct TransferCounts {
  std::uint64_t points = 0, transferred = 0, compared = 0, agree = 0;
  void add(const std::vector<std::uint16_t>& labels, const PointCloud& scan) {
    points += labels.size();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] == 0) continue;
      ++transferred;
      if (scan.has_label() && scan.label[i] != 0) ++compared, agree += labels[i] == scan.label[i];
    }
  }
};

std::unique_ptr<OdometryStage> transfer_poses(const LabelTransferRequest& r, const SourceInfo& s) {
  OdometryStage::Options o;
  o.make_cloud = false;
  if (r.poses == "gt") {
    if (!s.truth.base_trajectory) throw Error("--poses gt needs the simulator's ground truth", r.input);
    return OdometryStage::trajectory(*s.truth.base_trajectory, s, o);
  }
  io::Trajectory t = io::read_tum(r.poses);
  if (t.empty()) throw Error("the trajectory holds no poses", r.poses);
  return OdometryStage::trajectory(std::move(t), s, o);
}

}  // namespace

json run_label_transfer(const LabelTransferRequest& r, const SystemCallbacks& cb) {
  if (!(r.max_distance > 0)) throw Error("--max-distance must be positive");
  const PointCloud aggregate = io::read_cloud(r.cloud).cloud;
  if (!aggregate.has_label()) throw Error("the aggregated cloud has no per-point labels", r.cloud);
  const std::unique_ptr<FrameSource> source = open_source(r.input);
  const SourceInfo& s = source->info();
  const learning::LabelIndex index(aggregate, r.max_distance);
  fs::create_directories(fs::path(r.out) / "labels");
  Runner runner(*source, RunnerConfig{}, RunnerCallbacks{cb.warning, cb.stop});
  runner.add(transfer_poses(r, s));
  TransferCounts n;
  std::size_t done = 0;
  FrameCallback transfer([&](const Frame& f) {
    // Every point kept, in scan order (D4.4 §3 re-deskew to the world frame).
    const odometry::WorldScan w = odometry::world_scan(f.scan, s.T_base_lidar, f.T_start, f.T_end, 0.0);
    const std::vector<std::uint16_t> labels = index.transfer(w.points);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", f.index);
    write_file_atomic((fs::path(r.out) / "labels" / name).string(),
                      std::string_view(reinterpret_cast<const char*>(labels.data()), labels.size() * sizeof(std::uint16_t)));
    n.add(labels, f.scan);
    if (cb.progress) cb.progress(++done, s.frames);
  });
  runner.observe(transfer);
  const RunStats stats = runner.run(r.max_frames);
  const auto ratio = [](std::uint64_t x, std::uint64_t y) { return y ? json(double(x) / double(y)) : json(nullptr); };
  const json rep = {{"cloud", r.cloud}, {"input", r.input}, {"poses", r.poses}, {"max_distance_m", r.max_distance},
                    {"scans", stats.processed}, {"points", n.points}, {"aggregate_points", aggregate.size()},
                    {"label_transfer", {{"coverage", ratio(n.transferred, n.points)},
                                        {"agreement", ratio(n.agree, n.compared)}, {"points_compared", n.compared}}}};
  write_file_atomic((fs::path(r.out) / "report.json").string(), rep.dump(2) + "\n");
  return rep;
}

}  // namespace sylva::pipeline
