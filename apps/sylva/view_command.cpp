#include "view_command.hpp"

#include <cstdio>
#include <filesystem>

#include "interrupt.hpp"
#include "sylva/core/error.hpp"
#include "sylva/viz/viewer.hpp"

namespace sylva::app {
namespace fs = std::filesystem;

int run_view(const ViewArgs& args) {
  if (!fs::is_directory(args.dir)) throw Error("no such output directory", args.dir);
  const fs::path web = args.web.empty() ? fs::path(viz::default_viewer_dir()) : fs::path(args.web);
  if (!fs::exists(web / "index.html")) throw Error("viewer page not found (index.html; build the sylva_web target, or --web DIR)", web.string());
  if (!fs::exists(web / "node_modules/three/build/three.module.js"))
    throw Error("three.js not installed beside the viewer page (the build runs npm ci in web/)", web.string());
  viz::ViewerServer server(viz::load_viewer_scene(args.dir, args.max_points), web.string(), args.dir, args.port);
  const InterruptGuard interrupt;
  const nlohmann::json& m = server.scene().meta;
  std::printf("sylva view: %s on http://127.0.0.1:%d/ (%zu of %zu map points; Ctrl-C to stop)\n", args.dir.c_str(), server.port(),
              std::size_t(m.value("/points/count"_json_pointer, 0)), std::size_t(m.value("/points/total"_json_pointer, 0)));
  std::fflush(stdout);
  server.serve(interrupt.stop(), [](const std::string& w) { std::fprintf(stderr, "sylva: warning: %s\n", w.c_str()); });
  std::printf("sylva view: stopped\n");
  return 0;
}

}  // namespace sylva::app
