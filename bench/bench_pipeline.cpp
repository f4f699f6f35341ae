// The full system's rate and CPU per frame, and its rate with one core kept busy (issue 22):
//   sylva_bench_pipeline [--frames N] [--preset P] [--seed S] [--camera] [--keep DIR]
// Simulates a fresh sequence (or reuses DIR), runs `sylva run` as a library call (no evaluation:
// what a robot runs) once on an otherwise idle machine and once while a child process spins on one
// core (the planner and drivers a robot always has), and prints one line:
//   pipeline hz=<h> cpu_ms_per_frame=<c> busy_hz=<b>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/pipeline/system.hpp"
#include "sylva/sim/sequence.hpp"

namespace {

// A child process that burns one core until killed.
pid_t start_spinner() {
  const pid_t pid = fork();
  if (pid == 0) {
    volatile unsigned long x = 0;
    for (;;) x = x + 1;
  }
  return pid;
}

nlohmann::json run_once(const std::string& seq, const std::string& out) {
  sylva::pipeline::SystemRequest r;
  r.command = sylva::pipeline::Command::Run;
  r.input = seq, r.out = out;
  r.model = SYLVA_SOURCE_DIR "/models/traversability.pt";
  r.evaluate = false;
  return sylva::pipeline::run_command(r);
}

}  // namespace

int main(int argc, char** argv) try {
  int frames = 300;
  std::uint64_t seed = 101;
  std::string preset = "backpack-forest", keep;
  bool camera = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--preset" && i + 1 < argc) preset = argv[++i];
    else if (a == "--keep" && i + 1 < argc) keep = argv[++i];
    else if (a == "--camera") camera = true;
    else throw sylva::Error("usage: sylva_bench_pipeline [--frames N] [--preset P] [--seed S] [--camera] [--keep DIR]", a);
  }
  const std::string dir = keep.empty() ? (std::filesystem::temp_directory_path() / "sylva_bench_pipeline").string() : keep;
  const std::string seq = dir + "/seq";
  if (!std::filesystem::exists(seq + "/sequence.yaml")) {
    sylva::sim::SimulateOptions sim;
    sim.preset = preset, sim.frames = frames, sim.seed = seed, sim.camera = camera, sim.out = seq;
    sylva::sim::simulate_sequence(sim, {});
  }
  const nlohmann::json idle = run_once(seq, dir + "/idle");
  const pid_t spinner = start_spinner();
  const nlohmann::json busy = run_once(seq, dir + "/busy");
  kill(spinner, SIGKILL);
  waitpid(spinner, nullptr, 0);
  if (keep.empty()) std::filesystem::remove_all(dir);
  std::printf("pipeline hz=%.2f cpu_ms_per_frame=%.1f busy_hz=%.2f\n", idle["hz"].get<double>(),
              idle["cpu_ms"]["total"]["mean"].get<double>(), busy["hz"].get<double>());
  return 0;
} catch (const sylva::Error& e) {
  std::fprintf(stderr, "sylva: error: %s\n", e.message().c_str());
  return 1;
}
