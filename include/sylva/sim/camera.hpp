#pragma once
// Pinhole camera: RGB rendering with shading and per-class colour/texture
// variation, and the ground-truth class image (issue 3, Overcoming Nature §V-B).
#include <cstdint>
#include <vector>

#include "sylva/core/lie.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {

struct CameraModel {
  int width = 640, height = 400;
  double fx = 400.0, fy = 400.0, cx = 320.0, cy = 200.0;  // pixels
  double max_range = 80.0;
};

struct CameraImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;    // width * height * 3
  std::vector<std::uint8_t> label;  // width * height, SemanticClass id (9 = sky where nothing is hit)
};

// Optical frame convention: z forward, x right, y down. T_world_camera is the
// optical frame's pose. Deterministic.
CameraImage render_camera(const Scene& scene, const CameraModel& model, const SE3& T_world_camera);

}  // namespace sylva::sim
