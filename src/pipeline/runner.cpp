#include "sylva/pipeline/runner.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "sylva/core/error.hpp"
#include "sylva/map/scan_input.hpp"
#include "sylva/pipeline/bounded_queue.hpp"

namespace sylva::pipeline {
namespace {

using clock_type = std::chrono::steady_clock;
using FrameQueue = BoundedQueue<Frame>;

// Which thread a stage runs on: pose + re-deskew | fusion + classification | mapping + grid.
int thread_of(StageId s) {
  switch (s) {
    case StageId::Read:
    case StageId::Odometry:
    case StageId::Redeskew: return 0;
    case StageId::Segmentation:
    case StageId::Fusion:
    case StageId::Classification: return 1;
    default: return 2;
  }
}

// Indices of the finite points, or nothing when all are (the gate then drops none).
std::vector<std::uint32_t> finite_index(const PointCloud& c) {
  std::vector<std::uint32_t> idx;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.xyz[i].allFinite()) idx.push_back(std::uint32_t(i));
  if (idx.size() == c.size()) idx.clear();
  return idx;
}

// The first exception of any thread, and the stop that it triggers.
class ErrorSlot {
 public:
  void set(std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e;
    failed_.store(true);
  }
  bool failed() const { return failed_.load(); }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
};

}  // namespace

Runner::Runner(const FrameSource& source, RunnerConfig config, RunnerCallbacks callbacks)
    : source_(source), config_(config), callbacks_(std::move(callbacks)) {}

Runner::~Runner() = default;

Stage& Runner::add(std::unique_ptr<Stage> stage) {
  if (!stages_.empty() && int(stage->id()) < int(stages_.back()->id()))
    throw Error(std::string("stage out of pipeline order: ") + stage_name(stage->id()));
  stages_.push_back(std::move(stage));
  return *stages_.back();
}

RunStats Runner::run(std::size_t max_frames) {
  RunStats stats;
  const SourceInfo& info = source_.info();
  const std::size_t frames = max_frames > 0 ? std::min(max_frames, info.frames) : info.frames;
  stats.frames_in_input = frames;

  // Stage groups, one thread each, in pipeline order; a queue in front of each and one to the observers.
  std::vector<std::vector<Stage*>> groups;
  int last_thread = -1;
  for (const auto& s : stages_) {
    if (thread_of(s->id()) != last_thread) groups.emplace_back(), last_thread = thread_of(s->id());
    groups.back().push_back(s.get());
  }
  std::vector<std::unique_ptr<FrameQueue>> queues;
  for (std::size_t g = 0; g <= groups.size(); ++g) queues.push_back(std::make_unique<FrameQueue>(config_.queue_capacity));
  ErrorSlot error;
  const auto close_all = [&] {
    for (auto& q : queues) q->close();
  };
  const auto stop_requested = [&] { return error.failed() || (callbacks_.stop && callbacks_.stop->load()); };

  ScanGate gate(callbacks_.warning);
  const auto t_begin = clock_type::now();
  std::thread reader([&] {
    try {
      std::size_t imu_next = 0;
      const std::vector<ImuSample>& imu = source_.imu();
      for (std::size_t k = 0; k < frames; ++k) {
        if (stop_requested()) {
          stats.interrupted = !error.failed();
          break;
        }
        Frame f;
        f.index = k;
        f.t_in = clock_type::now();
        std::optional<PointCloud> scan;
        std::string load_error;
        try {
          scan = source_.read_scan(k);
        } catch (const Error& e) {
          load_error = e.message();
        }
        if (scan) f.scan_index = finite_index(*scan), f.points_in_file = scan->size();
        std::optional<PointCloud> admitted = gate.admit(k, std::move(scan), load_error);  // bad scans: warn, skip
        if (!admitted) continue;
        f.scan = std::move(*admitted);
        const double t_end = map::scan_time_span(f.scan).second;
        while (imu_next < imu.size() && imu[imu_next].t <= t_end + 1e-9) f.imu.push_back(imu[imu_next++]);
        try {
          f.images = source_.read_images(k);
        } catch (const Error& e) {  // a missing or damaged image: the robot keeps going
          callbacks_.warning("camera frame " + std::to_string(k) + " skipped: " + e.message());
          stats.images_unreadable.push_back(k);
        }
        f.ms[std::size_t(StageId::Read)] = std::chrono::duration<double, std::milli>(clock_type::now() - f.t_in).count();
        if (!queues.front()->push(std::move(f))) break;
      }
    } catch (...) {
      error.set(std::current_exception());
      close_all();
    }
    queues.front()->close();
  });

  std::vector<std::thread> workers;
  for (std::size_t g = 0; g < groups.size(); ++g)
    workers.emplace_back([&, g] {
      try {
        while (std::optional<Frame> f = queues[g]->pop()) {
          for (Stage* s : groups[g]) s->process(*f);
          if (!queues[g + 1]->push(std::move(*f))) break;
        }
      } catch (...) {
        error.set(std::current_exception());
        close_all();
      }
      queues[g + 1]->close();
    });

  // Observers on this thread, in frame order.
  ImuGapWarning gaps(callbacks_.warning);
  try {
    while (std::optional<Frame> f = queues.back()->pop()) {
      gaps.frame(f->index, f->t_end, f->odometry && f->odometry->imu_gap);
      for (Observer* o : observers_) o->observe(*f);
      ++stats.processed;
    }
  } catch (...) {
    error.set(std::current_exception());
    close_all();
  }
  reader.join();
  for (std::thread& t : workers) t.join();
  error.rethrow();

  stats.wall_s = std::chrono::duration<double>(clock_type::now() - t_begin).count();
  stats.skipped = gate.report();
  stats.imu_gap_frames = gaps.frames();
  stats.threads = groups.size() + 2;
  stats.queue_high_water = nlohmann::json::object();
  static const char* const kThreadNames[] = {"odometry", "classification", "mapping"};
  for (std::size_t g = 0; g < groups.size(); ++g)
    stats.queue_high_water[kThreadNames[thread_of(groups[g].front()->id())]] = queues[g]->high_water();
  stats.queue_high_water["observers"] = queues.back()->high_water();
  return stats;
}

const char* stage_name(StageId s) {
  switch (s) {
    case StageId::Read: return "read";
    case StageId::Odometry: return "odometry";
    case StageId::Redeskew: return "redeskew";
    case StageId::Segmentation: return "segmentation";
    case StageId::Fusion: return "fusion";
    case StageId::Classification: return "classification";
    case StageId::Mapping: return "mapping";
    case StageId::Grid: return "grid";
    case StageId::Count: break;
  }
  return "?";
}

}  // namespace sylva::pipeline
