#pragma once
// The commands that run the system (src/pipeline/system.hpp): odometry, classify, fuse, map, grid,
// run, label-transfer, train. Options land in one SystemRequest per command; flags override the
// --config file's values.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sylva/pipeline/system.hpp"

namespace sylva::app {

struct PipelineArgs {
  pipeline::SystemRequest request;
  std::string config, T_base_lidar;
  int queue = 0;  // run --queue (0: the config's)
  // Overrides of config.segmentation for fuse (empty: the config's).
  std::string segmentation, class_map, dnn_model, dnn_model_config, input_size;
  bool no_imu = false, no_grid = false, no_camera = false, no_eval = false;
  pipeline::LabelTransferRequest transfer;
  std::vector<std::string> train, val;
  std::string train_out;
  int iterations = 0;
  bool resume = false, summary = false;
};

struct PipelineCommands {
  CLI::App *odometry = nullptr, *classify = nullptr, *fuse = nullptr, *map = nullptr, *grid = nullptr, *run = nullptr,
           *label_transfer = nullptr, *train = nullptr;
};

PipelineCommands add_pipeline_commands(CLI::App& app, PipelineArgs& a);
// Runs the pipeline command that was parsed and prints its summary; -1 when none was.
int run_pipeline_command(const PipelineCommands& c, PipelineArgs& a, bool progress);

}  // namespace sylva::app
