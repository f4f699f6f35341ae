#include "figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sylva/io/image.hpp"
#include "sylva/navigation/navigate.hpp"
#include "sylva/viz/draw.hpp"

namespace sylva::navigation {
namespace {

constexpr double kPxPerM = 5.0;

struct Canvas {
  io::Image8 im;
  Eigen::Vector2d lo;
  double height_m = 0.0;
  Eigen::Vector2d px(const Eigen::Vector2d& w) const { return {(w.x() - lo.x()) * kPxPerM, (height_m - (w.y() - lo.y())) * kPxPerM}; }
  void disc(const Eigen::Vector2d& w, double r_m, viz::Rgb c) {
    const Eigen::Vector2d p = px(w);
    const double r = std::max(0.7, r_m * kPxPerM);
    for (int dy = int(-r); dy <= int(r); ++dy) {
      const int half = int(std::sqrt(std::max(0.0, r * r - dy * dy)));
      viz::fill_rect(im, int(p.x()) - half, int(p.y()) + dy, 2 * half + 1, 1, c);
    }
  }
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, viz::Rgb c, int t) {
    const Eigen::Vector2d p = px(a), q = px(b);
    viz::draw_line(im, p.x(), p.y(), q.x(), q.y(), c, t);
  }
  void ring(const Eigen::Vector2d& w, double r_m, viz::Rgb c) {
    for (int k = 0; k < 24; ++k) {
      const double a = k * M_PI / 12, b = (k + 1) * M_PI / 12;
      line(w + r_m * Eigen::Vector2d(std::cos(a), std::sin(a)), w + r_m * Eigen::Vector2d(std::cos(b), std::sin(b)), c, 2);
    }
  }
};

Canvas make_canvas(const LiveSimulator& sim) {
  Eigen::Vector2d lo = sim.route().points().front(), hi = lo;
  for (const Eigen::Vector2d& p : sim.route().points()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const TruthSample& s : sim.truth()) lo = lo.cwiseMin(s.state.xy()), hi = hi.cwiseMax(s.state.xy());
  lo -= Eigen::Vector2d::Constant(8.0), hi += Eigen::Vector2d::Constant(8.0);
  Canvas c;
  c.lo = lo;
  c.height_m = hi.y() - lo.y();
  c.im = viz::blank(std::max(560, int(std::ceil((hi.x() - lo.x()) * kPxPerM))), int(std::ceil(c.height_m * kPxPerM)) + 40,
                    {236, 232, 220});
  return c;
}

void draw_world(Canvas& c, const LiveSimulator& sim) {
  const sim::World& w = sim.world();
  for (const sim::Disc& d : w.discs)
    if (d.label == id(SemanticClass::Grass)) c.disc(d.center.head<2>().cast<double>(), d.radius, {200, 225, 170});
  for (const sim::ObstacleDisc& d : sim::low_obstacles(w, sim.preset().robot_height_m, true))
    if (d.label == id(SemanticClass::Shrub)) c.disc(d.center, d.radius, {110, 170, 90});
  for (const sim::ObstacleDisc& d : sim.judge().rigid()) c.disc(d.center, d.radius, {70, 50, 35});
}

}  // namespace

void write_navigation_figure(const std::string& path, const LiveSimulator& sim, const io::Trajectory& estimate,
                             const io::Trajectory& truth) {
  Canvas c = make_canvas(sim);
  draw_world(c, sim);
  const std::vector<Eigen::Vector2d>& route = sim.route().points();
  for (std::size_t k = 1; k < route.size(); ++k) c.line(route[k - 1], route[k], {150, 150, 150}, 3);
  // The odometry path, put into the world at the first pose (as the robot put its route).
  if (!estimate.poses.empty() && !truth.poses.empty()) {
    const PlatformState e0 = planar(estimate.poses.front()), t0 = planar(truth.poses.front());
    const double d = t0.yaw - e0.yaw, cs = std::cos(d), sn = std::sin(d);
    auto to_world = [&](const SE3& T) {
      const Eigen::Vector2d r = planar(T).xy() - e0.xy();
      return Eigen::Vector2d(t0.xy() + Eigen::Vector2d(cs * r.x() - sn * r.y(), sn * r.x() + cs * r.y()));
    };
    for (std::size_t k = 1; k < estimate.poses.size(); ++k)
      c.line(to_world(estimate.poses[k - 1]), to_world(estimate.poses[k]), {240, 140, 30}, 1);
  }
  const std::vector<TruthSample>& tr = sim.truth();
  for (std::size_t k = 1; k < tr.size(); ++k)
    c.line(tr[k - 1].state.xy(), tr[k].state.xy(), tr[k].operator_driving ? viz::Rgb{200, 0, 200} : viz::Rgb{30, 80, 220}, 2);
  for (const Intervention& e : sim.interventions().events())
    c.ring(e.xy, 1.2, e.kind == "collision" ? viz::Rgb{230, 20, 20} : viz::Rgb{240, 200, 0});
  c.disc(route.front(), 0.8, {0, 160, 0});
  c.disc(route.back(), 0.8, {200, 0, 0});
  char legend[200];
  std::snprintf(legend, sizeof legend, "%zu collisions (red rings), %zu stuck (yellow rings)", sim.interventions().collisions(),
                sim.interventions().stuck());
  viz::draw_text(c.im, 6, c.im.height - 32, "route grey, driven blue (operator magenta), odometry orange", viz::kBlack, 1);
  viz::draw_text(c.im, 6, c.im.height - 16, legend, viz::kBlack, 1);
  io::write_png(path, c.im);
}

}  // namespace sylva::navigation
