#pragma once
// The threaded runner of D4.4 Fig. 2: a reader thread (scans, the IMU samples up to each scan's end,
// camera images, the fault gate), then the stages on up to three threads, linked by bounded queues so
// that a fast stage waits for a slow one and memory stays bounded, then the observers on a thread of
// their own. Threads: odometry (pose stage, re-deskew) | fusion + classification | mapping + grid.
// A stage is called from one thread only, in frame order; an exception in any thread stops the run
// and is rethrown by run().
#include <array>
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/scan_gate.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::pipeline {

struct RunnerConfig {
  std::size_t queue_capacity = 4;  // frames each queue between threads holds at most
  template <class V>
  void visit(V& v) { v("queue_capacity", queue_capacity); }
};

struct RunnerCallbacks {
  WarningSink warning = [](const std::string&) {};  // a skipped scan, an IMU gap, an unreadable image
  const std::atomic<bool>* stop = nullptr;          // once set (SIGINT), no further scan is read
};

struct RunStats {
  std::size_t frames_in_input = 0, processed = 0, imu_gap_frames = 0;
  nlohmann::json skipped;  // ScanGate::report()
  std::vector<std::size_t> images_unreadable;  // frames whose camera image could not be read (they go on without)
  bool interrupted = false;
  double wall_s = 0.0;     // from the first read to the last observer
  // CPU time (ms) over the run: per stage, its thread and the TBB workers in its arena (the Read
  // slot: the reader thread); in all, the whole process (observers and idle spinning included).
  std::array<double, kStageCount> stage_cpu_ms{};
  double cpu_ms_total = 0.0;
  std::size_t threads = 0;
  nlohmann::json queue_high_water;  // per queue, named by the stage it feeds
};

class Runner {
 public:
  Runner(const FrameSource& source, RunnerConfig config, RunnerCallbacks callbacks = {});
  ~Runner();
  // Stages in pipeline order (StageId order); the runner places them on their threads.
  Stage& add(std::unique_ptr<Stage> stage);
  // Observers are not owned and see every processed frame, in order.
  void observe(Observer& observer) { observers_.push_back(&observer); }
  // Runs the first max_frames scans (0: all). Throws what a stage or observer threw.
  RunStats run(std::size_t max_frames = 0);

 private:
  const FrameSource& source_;
  RunnerConfig config_;
  RunnerCallbacks callbacks_;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::vector<Observer*> observers_;
};

}  // namespace sylva::pipeline
