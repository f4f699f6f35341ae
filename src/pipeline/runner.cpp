#include "sylva/pipeline/runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "sylva/core/error.hpp"
#include "sylva/odometry/deskew.hpp"
#include "sylva/pipeline/bounded_queue.hpp"

#include <time.h>

#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_scheduler_observer.h>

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

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// A stage's own TBB arena and the CPU time its worker threads spend in it (entry to exit, the
// spinning between tasks included): with the stage thread's own CPU inside process(), everything
// the stage costs (report.json cpu_ms, issue 22).
class StageArena : public tbb::task_scheduler_observer {
 public:
  StageArena() : tbb::task_scheduler_observer(arena_) {
    arena_.initialize();
    observe(true);
  }
  ~StageArena() override { observe(false); }
  template <class F>
  void execute(F&& f) { arena_.execute(std::forward<F>(f)); }
  void on_scheduler_entry(bool worker) override {
    if (worker) entered_ = thread_cpu_ms();
  }
  void on_scheduler_exit(bool worker) override {
    if (worker) add(thread_cpu_ms() - entered_);
  }
  double worker_ms() const { return worker_ms_.load(); }

 private:
  void add(double ms) {
    double v = worker_ms_.load();
    while (!worker_ms_.compare_exchange_weak(v, v + ms)) {
    }
  }
  tbb::task_arena arena_;
  std::atomic<double> worker_ms_{0.0};
  static thread_local double entered_;  // a worker is in one arena at a time
};
thread_local double StageArena::entered_ = 0.0;

// One run's threads, queues and shared state: the reader, a worker per stage group, the observers.
class RunThreads {
 public:
  RunThreads(const FrameSource& source, const RunnerConfig& config, const RunnerCallbacks& cb,
             std::vector<std::vector<Stage*>> groups, const std::vector<Observer*>& observers)
      : source_(source), cb_(cb), groups_(std::move(groups)), observers_(observers), gate_(cb.warning),
        gaps_(cb.warning, "IMU gap", "constant-velocity prediction until it ends"),
        degenerate_(cb.warning, "degenerate registration", "the motion prior holds the pose along it (frames.csv: degenerate)") {
    for (std::size_t g = 0; g <= groups_.size(); ++g) queues_.push_back(std::make_unique<FrameQueue>(config.queue_capacity));
    for (std::size_t s = 0; s < kStageCount; ++s) arenas_[s] = std::make_unique<StageArena>();
  }

  RunStats run(std::size_t frames) {
    stats_.frames_in_input = frames;
    const auto t_begin = clock_type::now();
    const double cpu_begin = process_cpu_ms();
    std::thread reader([&] { guarded([&] { read(frames); }), queues_.front()->close(); });
    std::vector<std::thread> workers;
    for (std::size_t g = 0; g < groups_.size(); ++g)
      workers.emplace_back([&, g] { guarded([&] { work(g); }), queues_[g + 1]->close(); });
    guarded([&] { observe(); });  // on this thread, in frame order
    reader.join();
    for (std::thread& t : workers) t.join();
    error_.rethrow();
    stats_.wall_s = std::chrono::duration<double>(clock_type::now() - t_begin).count();
    stats_.cpu_ms_total = process_cpu_ms() - cpu_begin;
    for (std::size_t s = 0; s < kStageCount; ++s) stats_.stage_cpu_ms[s] += arenas_[s]->worker_ms();
    stats_.skipped = gate_.report();
    stats_.imu_gap_frames = gaps_.frames();
    stats_.threads = groups_.size() + 2;
    stats_.queue_high_water = nlohmann::json::object();
    static const char* const kThreadNames[] = {"odometry", "classification", "mapping"};
    for (std::size_t g = 0; g < groups_.size(); ++g)
      stats_.queue_high_water[kThreadNames[thread_of(groups_[g].front()->id())]] = queues_[g]->high_water();
    stats_.queue_high_water["observers"] = queues_.back()->high_water();
    return stats_;
  }

 private:
  // Runs f; an exception stops every thread (queues closed) and is kept for run() to rethrow.
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (...) {
      error_.set(std::current_exception());
      for (auto& q : queues_) q->close();
    }
  }

  void read(std::size_t frames) {
    for (std::size_t k = 0; k < frames; ++k) {
      if (error_.failed()) break;
      if (cb_.stop && cb_.stop->load()) {
        stats_.interrupted = true;
        break;
      }
      std::optional<Frame> f = read_frame(k);
      if (f && !queues_.front()->push(std::move(*f))) break;
    }
  }

  // Scan k through the fault gate (bad scans: a warning and no frame), the IMU samples up to its
  // end, its camera images (one that cannot be read: a warning, the frame goes on without it).
  std::optional<Frame> read_frame(std::size_t k) {
    const double cpu0 = thread_cpu_ms();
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
    std::optional<PointCloud> admitted = gate_.admit(k, std::move(scan), load_error);
    if (!admitted) return std::nullopt;
    f.scan = std::move(*admitted);
    const double t_end = scan_time_span(f.scan).second;
    const std::vector<ImuSample>& imu = source_.imu();
    while (imu_next_ < imu.size() && imu[imu_next_].t <= t_end + 1e-9) f.imu.push_back(imu[imu_next_++]);
    try {
      f.images = source_.read_images(k);
    } catch (const Error& e) {
      cb_.warning("camera frame " + std::to_string(k) + " skipped: " + e.message());
      stats_.images_unreadable.push_back(k);
    }
    f.ms[std::size_t(StageId::Read)] = std::chrono::duration<double, std::milli>(clock_type::now() - f.t_in).count();
    stats_.stage_cpu_ms[std::size_t(StageId::Read)] += thread_cpu_ms() - cpu0;
    return f;
  }

  void work(std::size_t g) {
    while (std::optional<Frame> f = queues_[g]->pop()) {
      for (Stage* s : groups_[g]) {
        const std::size_t id = std::size_t(s->id());
        const double cpu0 = thread_cpu_ms();
        arenas_[id]->execute([&] { s->process(*f); });
        stats_.stage_cpu_ms[id] += thread_cpu_ms() - cpu0;  // this group's thread only writes its stages
      }
      if (!queues_[g + 1]->push(std::move(*f))) break;
    }
  }

  void degenerate_frame(const Frame& f) {
    const odometry::Degeneracy& d = f.odometry->degeneracy;
    char along[96] = "";
    if (d.degenerate)
      std::snprintf(along, sizeof along, ", weakest translation along (%.2f, %.2f, %.2f)", d.weak_translation.x(),
                    d.weak_translation.y(), d.weak_translation.z());
    degenerate_.frame(f.index, f.t_end, d.degenerate, along);
  }

  void observe() {
    while (std::optional<Frame> f = queues_.back()->pop()) {
      gaps_.frame(f->index, f->t_end, f->odometry && f->odometry->imu_gap);
      if (f->odometry) degenerate_frame(*f);
      for (Observer* o : observers_) o->observe(*f);
      ++stats_.processed;
    }
  }

  const FrameSource& source_;
  const RunnerCallbacks& cb_;
  std::vector<std::vector<Stage*>> groups_;
  const std::vector<Observer*>& observers_;
  std::vector<std::unique_ptr<FrameQueue>> queues_;  // in front of each group, then to the observers
  ErrorSlot error_;
  ScanGate gate_;
  StretchWarning gaps_, degenerate_;
  std::size_t imu_next_ = 0;
  std::array<std::unique_ptr<StageArena>, kStageCount> arenas_;
  RunStats stats_;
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
  const std::size_t frames = max_frames > 0 ? std::min(max_frames, source_.info().frames) : source_.info().frames;
  // Stage groups, one thread each, in pipeline order.
  std::vector<std::vector<Stage*>> groups;
  int last_thread = -1;
  for (const auto& s : stages_) {
    if (thread_of(s->id()) != last_thread) groups.emplace_back(), last_thread = thread_of(s->id());
    groups.back().push_back(s.get());
  }
  RunThreads threads(source_, config_, callbacks_, std::move(groups), observers_);
  return threads.run(frames);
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
