#include "sylva/sim/obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace sylva::sim {

std::vector<ObstacleDisc> low_obstacles(const World& w, double robot_height, bool shrubs) {
  std::vector<ObstacleDisc> out;
  auto low = [&](const Eigen::Vector3f& p) { return p.z() - w.terrain.height(p.x(), p.y()) < robot_height; };
  auto add = [&](double x, double y, double r, std::uint16_t l) { out.push_back({Eigen::Vector2d(x, y), r, l}); };
  constexpr double kStep = 0.05;  // m along a cone's axis (half the truth raster's 0.1 m cells)
  for (const Cone& c : w.cones) {
    const auto l = c.label;
    if (l != id(SemanticClass::Stem) && l != id(SemanticClass::Deadwood) && l != id(SemanticClass::Rock)) continue;
    if (!low(c.p0) && !low(c.p1)) continue;
    const double len = (c.p1 - c.p0).head<2>().norm();
    const int steps = std::max(1, int(std::ceil(len / kStep)));
    for (int s = 0; s <= steps; ++s) {
      const double a = double(s) / steps;
      const Eigen::Vector3f p = c.p0 + float(a) * (c.p1 - c.p0);
      if (low(p)) add(p.x(), p.y(), c.r0 + a * (c.r1 - c.r0), l);
    }
  }
  if (shrubs)
    for (const Disc& d : w.discs)
      if (d.label == id(SemanticClass::Shrub) && low(d.center)) add(d.center.x(), d.center.y(), d.radius, d.label);
  for (const Sphere& s : w.spheres)
    if ((s.label == id(SemanticClass::Rock) || (shrubs && s.label == id(SemanticClass::Shrub))) && low(s.center))
      add(s.center.x(), s.center.y(), s.radius, s.label);
  for (const Mesh& m : w.meshes) {
    if (m.label != id(SemanticClass::Rock) || m.vertices.empty()) continue;
    Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const Eigen::Vector3f c = 0.5f * (lo + hi);
    add(c.x(), c.y(), 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y()), m.label);
  }
  return out;
}

}  // namespace sylva::sim
