#pragma once
// The commands of ARCHITECTURE.md as library calls: each is the runner with the stages it needs,
// the observers that evaluate against whatever truth the source has, the outputs it writes into
// `out`, and report.json. `sylva run` is all stages; `odometry`, `classify`, `fuse`, `map`, `grid`
// are the same runner with fewer. The CLI only parses arguments and prints the returned report.
#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/pipeline/frame_source.hpp"
#include "sylva/pipeline/system_config.hpp"

namespace sylva::pipeline {

enum class Command { Odometry, Classify, Fuse, Map, Grid, Run };
const char* to_string(Command c);

struct SystemRequest {
  Command command = Command::Run;
  std::string input, out;
  SystemConfig config;
  SourceOptions source;
  // odometry (sylva's LIO) | gt (the simulator's) | none | a TUM file of base poses;
  // auto: odometry, or for fuse the simulator's poses where they exist, else none.
  std::string poses = "auto";
  // model (the network) | labels (the simulator's classes as targets) | none; auto: model for run
  // and classify, labels for map where the scans have them.
  std::string scores = "auto";
  // The grid's classes: camera | network | labels | geometry; auto: camera where the source has
  // images (run), else the network (run) or labels (grid).
  std::string semantics = "auto";
  std::string model;           // default: models/traversability.pt (working directory or source tree)
  bool use_imu = true;         // false: LiDAR-only odometry
  bool grid = true;            // run: false skips the grid
  bool camera = true;          // run: false skips camera fusion
  bool evaluate = true;        // false: no evaluation against the source's truth (production runs)
  std::string mcap;            // odometry, run: the results as ROS 2 messages in an MCAP file
  std::string overlay_colour = "class";  // fuse: class | range
  std::size_t max_frames = 0;  // 0: all
};

struct SystemCallbacks {
  WarningSink warning = [](const std::string&) {};
  WarningSink note = [](const std::string&) {};
  std::function<void(std::size_t done, std::size_t total)> progress;
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT: finish with the frames so far
};

// Runs the command, writes its outputs (each file atomically) and returns report.json's content.
// Throws sylva::Error for bad input or options.
nlohmann::json run_command(const SystemRequest& request, const SystemCallbacks& callbacks = {});

// D4.4 §3 label transfer: the labels of an aggregated labelled cloud (world frame) onto every scan
// of `input` by its poses (gt, or a TUM file of base poses): out/labels/NNNNNN.bin (uint16 per point)
// and report.json with coverage and, where the scans have labels, agreement.
struct LabelTransferRequest {
  std::string cloud, input, out;
  std::string poses = "gt";
  double max_distance = 0.2;  // m, nearest-neighbour limit
  std::size_t max_frames = 0;
};
nlohmann::json run_label_transfer(const LabelTransferRequest& request, const SystemCallbacks& callbacks = {});

// models/traversability.pt of the working directory, else of the source tree beside the binary.
std::string default_model_path();

}  // namespace sylva::pipeline
