#pragma once
// The robot's loop as a runner observer: after every stage has processed scan k, the odometry pose
// and the map window of the frame go to the Navigator, and its command for period
// k + Handshake::kLatency to the live source. It reads nothing the stages or the simulator are
// changing (their threads run on meanwhile): the frame, and the simulator's constants. The only
// truth it takes is the start pose, once (the GNSS fix and heading that put the coarse route into
// the odometry frame).
#include <atomic>
#include <optional>
#include <vector>

#include "live_source.hpp"
#include "sylva/io/trajectory.hpp"
#include "sylva/navigation/navigator.hpp"
#include "sylva/pipeline/stage.hpp"

namespace sylva::navigation {

class Controller : public pipeline::Observer {
 public:
  Controller(const PlannerConfig& config, MapVariant variant, LiveSimulator& sim, Handshake& handshake,
             double time_limit_s, std::atomic<bool>& stop)
      : config_(config), variant_(variant), sim_(sim), handshake_(handshake), time_limit_(time_limit_s), stop_(stop) {}
  void set_interrupt(const std::atomic<bool>* interrupt) { interrupt_ = interrupt; }
  void observe(const pipeline::Frame& frame) override;

  const io::Trajectory& estimate() const { return estimate_; }
  const std::optional<Navigator>& navigator() const { return navigator_; }
  bool timed_out() const { return timed_out_; }
  std::size_t observed() const { return observed_; }

 private:
  void start(const pipeline::Frame& f);
  PlannerConfig config_;
  MapVariant variant_;
  LiveSimulator& sim_;
  Handshake& handshake_;
  double time_limit_;
  std::atomic<bool>& stop_;
  const std::atomic<bool>* interrupt_ = nullptr;
  std::optional<Navigator> navigator_;
  io::Trajectory estimate_;
  bool timed_out_ = false;
  std::size_t observed_ = 0;
};

}  // namespace sylva::navigation
