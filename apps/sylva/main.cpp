// sylva command line: parses arguments, calls the library, reports.
// Exit codes (ARCHITECTURE.md): 0 success, 1 runtime error, 2 usage error; every error is one line
// `sylva: error: <what> (<context>)` on stderr.
#include <unistd.h>

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "navigate_command.hpp"
#include "pipeline_cli.hpp"
#include "sylva/core/allocator.hpp"
#include "sylva/core/error.hpp"
#include "tools.hpp"
#include "view_command.hpp"

namespace {

CLI::App* add_view(CLI::App& app, sylva::app::ViewArgs& vw) {
  CLI::App* view = app.add_subcommand("view", "Serve a 3D viewer of an output directory on 127.0.0.1 (three.js page, Ctrl-C to stop)");
  view->add_option("DIR", vw.dir, "Output directory of sylva run, map or grid")->required();
  view->add_option("--port", vw.port, "TCP port on 127.0.0.1 (0: any free port)")->capture_default_str();
  view->add_option("--max-points", vw.max_points, "Map points sent at most (voxel-decimated beyond)")->capture_default_str();
  view->add_option("--web", vw.web, "The viewer page's folder (default: viewer/ beside the binary)");
  return view;
}

}  // namespace

int main(int argc, char** argv) {
  sylva::keep_freed_memory_in_heap();
  CLI::App app{"sylva: LiDAR-inertial odometry and traversability mapping under forest canopy", "sylva"};
  app.set_version_flag("--version", std::string(SYLVA_VERSION));
  // At most one subcommand; "none" is reported after parsing so that an unknown flag is named as such.
  app.require_subcommand(0, 1);
  bool quiet = false, progress = false;
  app.add_flag("--quiet", quiet, "No progress output");
  app.add_flag("--progress", progress, "Force progress output even when not on a terminal");
  sylva::app::ToolArgs tool_args;
  const sylva::app::ToolCommands tools = sylva::app::add_tool_commands(app, tool_args);
  sylva::app::PipelineArgs pipeline_args;
  const sylva::app::PipelineCommands commands = sylva::app::add_pipeline_commands(app, pipeline_args);
  sylva::app::ViewArgs view_args;
  CLI::App* view = add_view(app, view_args);
  sylva::app::NavigateArgs navigate_args;
  const sylva::app::NavigateCommands navigate = sylva::app::add_navigate_commands(app, navigate_args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "sylva: error: " << e.what() << " (run 'sylva --help')\n";
    return 2;
  }
  if (app.get_subcommands().empty()) {
    std::cerr << "sylva: error: a command is required: info, convert, simulate, odometry, classify, fuse, map, grid, run, "
                 "label-transfer, train, eval, config, view, navigate or navigate-bench (run 'sylva --help')\n";
    return 2;
  }
  const bool show_progress = !quiet && (progress || isatty(2));
  try {
    if (const int rc = sylva::app::run_tool(tools, tool_args, show_progress); rc >= 0) return rc;
    if (const int rc = sylva::app::run_pipeline_command(commands, pipeline_args, show_progress); rc >= 0) return rc;
    if (*view) return sylva::app::run_view(view_args);
    if (const int rc = sylva::app::run_navigate_command(navigate, navigate_args, show_progress); rc >= 0) return rc;
  } catch (const sylva::Error& e) {
    std::cerr << "sylva: error: " << e.message() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "sylva: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sylva: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
