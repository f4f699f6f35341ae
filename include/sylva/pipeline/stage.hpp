#pragma once
// A stage of the system (D4.4 Fig. 2, Overcoming Nature Fig. 4) has one entry: process(frame), which
// reads what earlier stages wrote into the frame and adds its own result. The runner (runner.hpp)
// owns the threads and the queues; a stage owns its state (the odometry's local map, the VDB map,
// the grid) and is only ever called from one thread, in frame order.
//
// An Observer sees every frame after the last stage, on a thread of its own, and then the end of
// the run: evaluation against ground truth, per-frame outputs, progress. It never changes a frame
// and nothing the stages compute depends on it.
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/pipeline/frame.hpp"

namespace sylva::pipeline {

class Stage {
 public:
  virtual ~Stage() = default;
  virtual StageId id() const = 0;
  // Throws sylva::Error for input it cannot work with (the run stops with that message).
  virtual void process(Frame& frame) = 0;
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void observe(const Frame& frame) = 0;
  // After the last frame (also after an interrupt); adds its blocks to the report.
  virtual void finish(nlohmann::json& report) { (void)report; }
};

}  // namespace sylva::pipeline
