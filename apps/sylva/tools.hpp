#pragma once
// The commands that run no pipeline: info, convert, eval trajectory, simulate, config.
#include <string>

#include <CLI/CLI.hpp>

#include "sylva/sim/sequence.hpp"

namespace sylva::app {

struct ToolArgs {
  std::string info_input, info_labels, info_meta, info_sensor;
  bool info_json = false;
  std::string convert_in, convert_out, convert_format;
  bool convert_ascii = false;
  std::string eval_gt, eval_est, eval_gt_times, eval_est_times, eval_align = "se3";
  double eval_delta = 10.0;
  bool eval_all_pairs = false, eval_json = false;
  sim::SimulateOptions simulate;
};

struct ToolCommands {
  CLI::App *info = nullptr, *convert = nullptr, *eval_trajectory = nullptr, *simulate = nullptr, *config = nullptr;
};

ToolCommands add_tool_commands(CLI::App& app, ToolArgs& a);
// Runs the tool command that was parsed; -1 when none of them was.
int run_tool(const ToolCommands& c, const ToolArgs& a, bool progress);

}  // namespace sylva::app
