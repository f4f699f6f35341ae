#pragma once
// `sylva navigate` (one closed-loop run) and `sylva navigate-bench` (the three map variants on N
// seeds, one table): argument parsing and printing; the system is src/navigation.
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sylva::app {

struct NavigateArgs {
  std::string preset = "ugv-trail", out, map = "merged", config, model;
  std::uint64_t seed = 1;
  double distance = 200.0, time_limit = 0.0;
  std::vector<std::uint64_t> seeds;                        // bench
  std::vector<std::string> maps{"merged", "elevation", "vdb"};  // bench
};

struct NavigateCommands {
  CLI::App* navigate = nullptr;
  CLI::App* bench = nullptr;
};

NavigateCommands add_navigate_commands(CLI::App& app, NavigateArgs& args);
// -1 when neither command was given.
int run_navigate_command(const NavigateCommands& commands, const NavigateArgs& args, bool progress);

}  // namespace sylva::app
