// Projection overlay for calibration checking (Overcoming Nature §V-B).
#include <algorithm>
#include <cmath>

#include "sylva/core/classes.hpp"
#include "sylva/core/error.hpp"
#include "sylva/fusion/fusion.hpp"

namespace sylva::fusion {

std::array<std::uint8_t, 3> class_colour(std::uint16_t c) {
  static const std::array<std::uint8_t, 3> kColours[kNumClasses] = {
      {0, 0, 0},        // unknown
      {140, 90, 40},    // ground: brown
      {170, 240, 60},   // grass: light green
      {0, 140, 90},     // shrub: teal green
      {230, 40, 40},    // stem: red
      {20, 90, 20},     // canopy: dark green
      {150, 150, 150},  // rock
      {120, 50, 160},   // deadwood: purple
      {255, 0, 255},    // dynamic: magenta
      {80, 160, 255},   // sky
  };
  return kColours[c < kNumClasses ? c : 0];
}

namespace {

// Range colour: red (near) -> yellow -> green -> cyan -> blue (far), over 0..max_range.
std::array<std::uint8_t, 3> range_colour(double r, double max_range) {
  const double h = std::clamp(r / max_range, 0.0, 1.0) * 4.0;  // 0..4 segments
  const int seg = std::min(3, int(h));
  const auto f = std::uint8_t(std::lround(255.0 * (h - seg)));
  const auto g = std::uint8_t(255 - f);
  switch (seg) {
    case 0: return {255, f, 0};
    case 1: return {g, 255, 0};
    case 2: return {0, 255, f};
    default: return {0, g, 255};
  }
}

}  // namespace

io::Image8 overlay(const io::Image8& image, const PointCloud& scan, const SE3& T_camera_lidar,
                   const CameraModel& camera, OverlayColour colour, const PointCloud* fused, int radius_px) {
  check_camera(camera);
  if (image.width != camera.width || image.height != camera.height)
    throw Error("overlay image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                ", the camera " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  if (colour == OverlayColour::Class && (!fused || fused->label.size() != scan.size()))
    throw Error("a class overlay needs the fused cloud of the same scan");
  io::Image8 out{image.width, image.height, 3, {}};
  out.data.resize(std::size_t(image.width) * image.height * 3);
  for (std::size_t i = 0; i < std::size_t(image.width) * image.height; ++i)
    for (int k = 0; k < 3; ++k)
      out.data[3 * i + k] = image.channels >= 3 ? image.data[image.channels * i + k] : image.data[image.channels * i];
  // Far points first so that near ones stay on top.
  std::vector<std::pair<float, std::size_t>> order;
  std::vector<Eigen::Vector2d> uv(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (colour == OverlayColour::Class && fused->label[i] == 0) continue;
    const Eigen::Vector3d p = T_camera_lidar * scan.xyz[i];
    if (!(p.z() > 0.1) || std::abs(p.x()) > 3.0 * p.z() || std::abs(p.y()) > 3.0 * p.z()) continue;
    const auto q = project(camera, p);
    if (!q || q->x() < -radius_px || q->y() < -radius_px || q->x() > camera.width + radius_px ||
        q->y() > camera.height + radius_px)
      continue;
    uv[i] = *q;
    order.emplace_back(float(p.norm()), i);
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [r, i] : order) {
    const auto c = colour == OverlayColour::Range ? range_colour(r, 30.0) : class_colour(fused->label[i]);
    const int cu = int(std::lround(uv[i].x())), cv = int(std::lround(uv[i].y()));
    for (int dv = -radius_px; dv <= radius_px; ++dv)
      for (int du = -radius_px; du <= radius_px; ++du) {
        const int u = cu + du, v = cv + dv;
        if (du * du + dv * dv > radius_px * radius_px + radius_px || u < 0 || v < 0 || u >= out.width || v >= out.height)
          continue;
        std::copy(c.begin(), c.end(), out.data.begin() + 3 * (std::size_t(v) * out.width + u));
      }
  }
  return out;
}

}  // namespace sylva::fusion
