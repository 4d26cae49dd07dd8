#include <gtest/gtest.h>

#include <cmath>

#include "floe/planning/lawnmower.hpp"

using namespace floe::planning;

TEST(Lawnmower, BoustrophedonWaypointsPerDepth) {
  LawnmowerSpec s;
  s.box_min = {30, 30};
  s.box_max = {150, 270};
  s.spacing = 40;
  s.depths = {10, 20};
  const auto w = lawnmower_waypoints(s);
  // Legs along north at y = 30, 70, ..., 270 (7 legs), two points each, twice.
  ASSERT_EQ(w.size(), 28u);
  EXPECT_EQ(w[0], Eigen::Vector3d(30, 30, 10));
  EXPECT_EQ(w[1], Eigen::Vector3d(150, 30, 10));
  EXPECT_EQ(w[2], Eigen::Vector3d(150, 70, 10));  // the next leg runs back
  EXPECT_EQ(w[3], Eigen::Vector3d(30, 70, 10));
  EXPECT_EQ(w[14].z(), 20.0);
}

TEST(Lawnmower, PlansFollowTheWaypointsWithinTheBounds) {
  LawnmowerSpec s;
  s.box_min = {50, 50};
  s.box_max = {250, 250};
  s.spacing = 50;
  s.depths = {12};
  LawnmowerPlanner planner(s);
  Constraints c;
  c.ice_draft = 2.0;
  const Horizon h{20, 2.0};
  State eta;
  eta << 20, 20, 10, 0, 0.7;
  double first_distance = 0;
  for (int call = 0; call < 90; ++call) {
    const Plan p = planner.plan(eta, 2.0 * call, c, h);
    EXPECT_LE(c.max_violation(p.inputs, p.states), 1e-9) << "call " << call;
    const Eigen::Vector3d wp = planner.waypoints()[planner.current_waypoint()];
    const double d = std::hypot(eta[0] - wp.x(), eta[1] - wp.y());
    if (call == 0) first_distance = d;
    eta = p.states.col(0);  // fly the first step
  }
  EXPECT_GT(first_distance, 0.0);
  // 180 s at 2 m/s: 42 m to the first corner, a 200 m leg, 50 m across: the 4th waypoint is next.
  EXPECT_GE(planner.current_waypoint(), 3u);
  EXPECT_NEAR(eta[2], 12.0, 0.5);             // at the survey depth
  EXPECT_THROW(LawnmowerPlanner(LawnmowerSpec{{0, 0}, {10, 10}, 0.0, {10}, true, 8, 0.5, 0.5}), std::invalid_argument);
}

TEST(Lawnmower, PlansTurnAwayFromARidgeMarginAcrossALegAndSkipItsWaypoints) {
  // The first leg (y = 30, north) runs into a ridge margin from the surface
  // to below the survey depth; its second waypoint lies inside another.
  LawnmowerSpec s;
  s.box_min = {30, 30};
  s.box_max = {270, 270};
  s.spacing = 60;
  s.depths = {12};
  LawnmowerPlanner planner(s);
  Constraints c;
  c.ice_draft = 2.0;
  c.bounds.x = c.bounds.y = {4.4, 295.6};
  c.ridges = {Ridge{{150, 30, 0}, {12, 24, 40}}, Ridge{{270, 30, 0}, {15, 15, 40}, 0.3}};
  const Horizon h{20, 2.0};
  State eta;
  eta << 20, 30, 12, 0, 0.0;
  double min_level = 1e9;
  for (int call = 0; call < 200; ++call) {
    const Plan p = planner.plan(eta, 2.0 * call, c, h);
    for (int k = 0; k < p.steps(); ++k)
      for (const Ridge& r : c.ridges) min_level = std::min(min_level, r.level(p.states.col(k).head<3>()));
    for (int k = 0; k < p.steps(); ++k) {
      ASSERT_GE(p.states(0, k), c.bounds.x.lo) << "call " << call;
      ASSERT_LE(p.states(0, k), c.bounds.x.hi) << "call " << call;
      ASSERT_GE(p.states(1, k), c.bounds.y.lo) << "call " << call;
      ASSERT_LE(p.states(1, k), c.bounds.y.hi) << "call " << call;
    }
    eta = p.states.col(0);
  }
  EXPECT_GE(min_level, 1.0) << "a plan entered a ridge margin";
  // 400 s: past the first ridge, the blocked corner skipped, onto the next legs.
  EXPECT_GE(planner.current_waypoint(), 3u);
}

namespace {

// A campaign world (config/campaigns/under_ice_hard.yaml, seed 11, world 0):
// four yawed ridges, two crossing the south-west faces, as the planners see
// them (ridge_margin 12 m on every semi-axis, the bounds 16.4 m inside the
// box); the lawnmower of config/under_ice.yaml from its start.
Ridge inflated(double x, double y, double a, double b, double h, double yaw_deg) {
  return Ridge{{x, y, 0}, Eigen::Vector3d(a, b, h) + Eigen::Vector3d::Constant(12.0), yaw_deg * M_PI / 180.0};
}

Constraints campaign_bounds() {
  Constraints c;
  c.ice_draft = 2.0;
  c.bounds.x = c.bounds.y = {16.4, 283.6};
  c.bounds.z = {4.4, 25.6};
  return c;
}

Constraints wedge_world() {
  Constraints c = campaign_bounds();
  const auto ridge = inflated;
  c.ridges = {ridge(214.624, -2.01232, 54.6349, 9.30139, 15.134, -60.9668),
              ridge(68.0836, 85.8866, 73.9361, 7.24383, 16.729, 25.1837),
              ridge(237.298, -6.81291, 101.861, 7.43963, 15.1765, -75.5381),
              ridge(36.4742, 105.062, 56.1801, 10.7696, 16.8612, 12.1378)};
  return c;
}

}  // namespace

TEST(Lawnmower, EscapeCircleClearOnlyAwayFromMarginsAndBounds) {
  Constraints c;
  c.bounds.x = c.bounds.y = {16.4, 283.6};
  c.ridges = {Ridge{{150, 150, 0}, {40, 20, 30}}};
  const double radius = escape_turn_radius(c);
  EXPECT_NEAR(radius, 2.0 / 0.150098, 1e-9);
  State eta;
  eta << 100, 50, 10, 0, 0.0;  // open water, heading north
  EXPECT_TRUE(escape_circle_clear(eta, 1.0, c));
  EXPECT_TRUE(escape_circle_clear(eta, -1.0, c));
  eta << 100, 16.4 + radius, 10, 0, 0.0;  // the left circle's far side beyond y = 16.4
  EXPECT_TRUE(escape_circle_clear(eta, 1.0, c));
  EXPECT_FALSE(escape_circle_clear(eta, -1.0, c));
  EXPECT_TRUE(has_escape(eta, c));
  eta << 150, 170 + 2 * radius - 3, 10, 0, 0.0;  // the left circle reaches 2 m into the ridge (at 10 m: to y = 168.9)
  EXPECT_FALSE(escape_circle_clear(eta, -1.0, c));
  EXPECT_TRUE(escape_circle_clear(eta, 1.0, c));
  eta << 150, 30, 10, 0, 0.0;  // between the face and the ridge: 2 R does not fit on either side
  c.ridges = {Ridge{{150, 60, 0}, {40, 20, 30}}};
  EXPECT_FALSE(has_escape(eta, c));
}

TEST(Lawnmower, NeverEntersAWedgeBetweenARidgeMarginAndAFace) {
  LawnmowerSpec s;
  s.box_min = {30, 30};
  s.box_max = {270, 270};
  s.spacing = 50;
  s.depths = {10};
  s.escape = true;
  LawnmowerPlanner planner(s);
  const Constraints c = wedge_world();
  const Horizon h{20, 2.0};
  State eta;
  eta << 47.4906, 49.5635, 9.93997, 0, 345.419 * M_PI / 180.0;
  ASSERT_TRUE(has_escape(eta, c));
  double worst = 1e9;
  for (int call = 0; call < 600; ++call) {  // 1200 s, flying the first step of each plan
    const Plan p = planner.plan(eta, 2.0 * call, c, h);
    for (int k = 0; k < p.steps(); ++k) worst = std::min(worst, clearance(p.states.col(k).head<3>(), c));
    ASSERT_TRUE(has_escape(p.states.col(0), c)) << "call " << call;
    eta = p.states.col(0);
  }
  // 36 points on the circle: a chord may cut a margin by its sagitta, R (1 - cos 5 deg) = 5 cm.
  EXPECT_GE(worst, -0.06) << "a plan entered a ridge margin or crossed a bound";
  EXPECT_GE(planner.current_waypoint() + planner.laps() * planner.waypoints().size(), 6u) << "the survey stalled";
}

TEST(Lawnmower, AFollowerThatSmoothsTheTurnsKeepsOutOfAChannelThatEndsAtAFace) {
  // config/campaigns/under_ice_hard.yaml, seed 21, world 7: two parallel
  // ridges whose margins leave a channel to the west face. The planner state
  // is flown as the STP flies it: each step's yaw rate is the mean of the
  // plan's and the last one (the input-rate weight smooths a step in r), so it
  // runs off the plan's circle; escape_margin keeps it out of the margins.
  LawnmowerSpec s;
  s.box_min = {30, 30};
  s.box_max = {270, 270};
  s.spacing = 50;
  s.depths = {10};
  s.escape = true;
  LawnmowerPlanner planner(s);
  Constraints c = campaign_bounds();
  c.ridges = {inflated(150.329, 22.3946, 107.453, 11.5659, 15.0196, 36.2223),
              inflated(314.354, 118.719, 61.3362, 7.6316, 15.0523, 49.3849),
              inflated(186.808, -16.2392, 95.5124, 7.31061, 16.7678, 37.3498),
              inflated(115.474, 313.908, 69.2097, 9.21348, 17.6778, 82.0666)};
  const Horizon h{20, 2.0};
  State eta;
  eta << 33.4411, 58.8833, 15.2211, 0, 238.804 * M_PI / 180.0;
  double r_last = 0.0, min_level = 1e9, past_bound = 0.0;
  for (int call = 0; call < 600; ++call) {
    const Plan p = planner.plan(eta, 2.0 * call, c, h);
    Input nu = p.inputs.col(0);
    nu[2] = 0.5 * (nu[2] + r_last);
    r_last = nu[2];
    eta = rk4_step(eta, nu, h.dt);
    for (const Ridge& r : c.ridges) min_level = std::min(min_level, r.level(eta.head<3>()));
    past_bound = std::max({past_bound, c.bounds.x.violation(eta[0]), c.bounds.y.violation(eta[1])});
  }
  // With escape_margin 0 this follower ran 14.8 m into a ridge margin.
  EXPECT_GE(min_level, 1.0) << "the follower entered a ridge margin";
  // The STP holds the bounds as hard constraints; the follower here does not (0.25 m).
  EXPECT_LE(past_bound, 1.0);
  EXPECT_GE(planner.current_waypoint() + planner.laps() * planner.waypoints().size(), 6u) << "the survey stalled";
}
