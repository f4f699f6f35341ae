#pragma once
// The live simulator as the runner's FrameSource: scan k is simulated only once the robot's command
// for period k exists, which the controller (an observer, after every stage has processed scan k-1)
// issues. The runner's reader thread therefore waits in read_scan(k) while the robot thinks, and the
// stages never run while the controller reads their maps.
#include <condition_variable>
#include <map>
#include <mutex>
#include <vector>

#include "sylva/navigation/live_sim.hpp"
#include "sylva/pipeline/frame_source.hpp"

namespace sylva::navigation {

// Commands by scan period. The controller issues the command for period k + kLatency after scan k
// (the robot acts on a map one scan old while the next scan is simulated: the reader and the
// stages overlap, and the result does not depend on the threads' timing).
class Handshake {
 public:
  static constexpr std::size_t kLatency = 2;
  void issue(std::size_t k, const VelocityCommand& c);
  // The latest command for a period <= k once one for a period >= k exists (a scan the gate
  // skipped issues nothing); after a long wait (a stage failed: nobody will issue it) a stop.
  VelocityCommand wait(std::size_t k);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::size_t, VelocityCommand> commands_;
};

class LiveSource : public pipeline::FrameSource {
 public:
  LiveSource(LiveSimulator& sim, Handshake& handshake, std::size_t max_frames);
  PointCloud read_scan(std::size_t k) const override;

 private:
  LiveSimulator& sim_;
  Handshake& handshake_;
};

}  // namespace sylva::navigation
