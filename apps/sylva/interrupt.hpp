#pragma once
// One Ctrl-C handling for every long command: SIGINT or SIGTERM sets a flag the runner polls, so the
// command finishes with the frames so far and valid outputs; a second one ends the process at once.
#include <atomic>
#include <csignal>

namespace sylva::app {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  const std::atomic<bool>& stop() const;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace sylva::app
