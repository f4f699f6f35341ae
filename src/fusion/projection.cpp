// Pinhole projection with plumb-bob distortion (OpenCV's model, cv::projectPoints).
#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/fusion/fusion.hpp"

namespace sylva::fusion {

void check_camera(const CameraModel& c) {
  if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0))
    throw Error("camera needs positive width, height, fx and fy (got " + std::to_string(c.width) + "x" +
                std::to_string(c.height) + ", fx " + std::to_string(c.fx) + ", fy " + std::to_string(c.fy) + ")");
}

std::optional<Eigen::Vector2d> project(const CameraModel& c, const Eigen::Vector3d& p) {
  if (!(p.z() > 0.0)) return std::nullopt;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const auto& d = c.distortion;  // k1 k2 p1 p2 k3
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return Eigen::Vector2d(c.fx * xd + c.cx, c.fy * yd + c.cy);
}

}  // namespace sylva::fusion
