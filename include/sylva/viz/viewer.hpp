#pragma once
// The 3D viewer of `sylva view` (issue 11): the data of one output directory as the page fetches it
// (/api/scene.json: report, trajectory, truth, grid rasters; /api/points.bin: the map's voxel
// centres with traversability and occupancy, decimated to a point budget) and a small HTTP server
// on 127.0.0.1 for it, the page (web/, three.js from npm) and the directory's own files.
#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace sylva::viz {

struct ViewerScene {
  nlohmann::json meta;
  std::string points;  // float32 x y z p_trav p_occ per point, little-endian (x86)
};

// Throws sylva::Error when the directory holds no sylva outputs.
ViewerScene load_viewer_scene(const std::string& dir, std::size_t max_points);

class ViewerServer {
 public:
  // Listens on 127.0.0.1:port (0: any free port); throws sylva::Error ("port already in use").
  ViewerServer(ViewerScene scene, std::string web_dir, std::string out_dir, int port);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;
  int port() const { return port_; }
  const ViewerScene& scene() const { return scene_; }
  // Answers requests until `stop` is set; a request that fails is a warning, the server goes on.
  void serve(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& warning);

 private:
  ViewerScene scene_;
  std::string web_, dir_;
  int socket_ = -1, port_ = 0;
};

// <binary's folder>/viewer: the build's copy of web/ with three.js (web/setup.sh).
std::string default_viewer_dir();

}  // namespace sylva::viz
