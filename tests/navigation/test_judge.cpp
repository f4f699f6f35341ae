// Collision and intervention accounting on scripted paths (issue 23).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sylva/navigation/judge.hpp"
#include "sylva/sim/obstacles.hpp"

using namespace sylva;
using namespace sylva::navigation;

TEST(Judge, FootprintAgainstDiscs) {
  CollisionJudge j({{Eigen::Vector2d(2.0, 0.0), 0.2, 0}}, Footprint{1.5, 1.2});
  PlatformState s;
  s.x = 2.0 - 0.75 - 0.2 - 0.01;  // front edge 1 cm short of the trunk
  EXPECT_FALSE(j.collides(s));
  s.x += 0.02;
  EXPECT_TRUE(j.collides(s));
  s.x = 2.0, s.y = 0.6 + 0.2 + 0.01;  // beside it
  EXPECT_FALSE(j.collides(s));
  s.yaw = M_PI / 2;  // turned: now 0.75 m to the side
  EXPECT_TRUE(j.collides(s));
  // A moving disc (a person) counts as well.
  PlatformState o;
  EXPECT_TRUE(j.collides(o, {{Eigen::Vector2d(0.8, 0.0), 0.3, 0}}));
}

TEST(Judge, ScriptedPathCountsCollisionsAndStuck) {
  // A straight route along x; a trunk at x = 10 on the path.
  const Route route({{0.0, 0.0}, {100.0, 0.0}});
  CollisionJudge judge({{Eigen::Vector2d(10.0, 0.0), 0.3, 0}}, Footprint{1.5, 1.2});
  InterventionLog log;
  PlatformLimits limits;
  PlatformState s;
  const double dt = 0.1;
  double t = 0.0;
  std::vector<double> resume_t, resume_x;
  // Script: drive at 1 m/s into the trunk, the operator backs it up, then stand still (stuck).
  for (int k = 0; k < 700; ++k, t += dt) {
    log.observe(t, s, route.progress(s.xy()), judge.collides(s));
    VelocityCommand c{1.0, 0.0};
    if (log.collisions() > 0) c = {0.0, 0.0};  // after the first collision the robot waits
    const bool was_operating = log.operator_active();
    if (auto op = log.operator_command(s, limits)) c = *op;
    if (was_operating && !log.operator_active()) resume_t.push_back(t), resume_x.push_back(s.x);
    PlatformState n = s;
    n.v = c.v, n.omega = c.omega;  // scripted: no acceleration limits
    s = step(n, c, limits, dt);
  }
  ASSERT_EQ(log.events().size(), 1u + 4u);
  EXPECT_EQ(log.collisions(), 1u);
  EXPECT_EQ(log.events()[0].kind, "collision");
  // The trunk touched when the front edge reached it: x = 10 - 0.3 - 0.75.
  EXPECT_NEAR(log.events()[0].xy.x(), 10.0 - 0.3 - 0.75, 0.11);
  // The operator backed it 2 m along the driven path (to within 0.15 m of the point >= 2 m back,
  // points every 0.1 m) at 0.4 m/s.
  ASSERT_GE(resume_t.size(), 4u);
  EXPECT_LT(resume_x[0], log.events()[0].xy.x() - 2.0 + 0.15 + 1e-9);
  EXPECT_GT(resume_x[0], log.events()[0].xy.x() - 2.1 - 0.1);  // one 0.04 m reverse step past
  EXPECT_NEAR(resume_t[0] - log.events()[0].t, (log.events()[0].xy.x() - resume_x[0]) / 0.4, 0.25);
  // Then standing still: stuck 10 s of autonomy after each intervention ended.
  EXPECT_EQ(log.stuck(), 4u);
  for (int e = 1; e <= 4; ++e) EXPECT_NEAR(log.events()[e].t - resume_t[e - 1], 10.0, 0.15);
  EXPECT_NEAR(log.events()[1].xy.x(), resume_x[0], 1e-9);
}
