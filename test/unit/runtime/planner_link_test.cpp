#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "floe/runtime/planner_link.hpp"

using floe::runtime::PlannerSettings;

TEST(PlannerLink, IceDraftFromTheDvl) {
  PlannerSettings s;
  s.default_draft = 1.5;
  EXPECT_EQ(floe::runtime::ice_draft(s, std::nullopt), 1.5);
  floe_msgs::ice_altitude_t m{};
  m.valid = true;
  m.vehicle_depth = 12.0;
  m.altitude = 9.5;
  m.max_range = 100;
  EXPECT_DOUBLE_EQ(floe::runtime::ice_draft(s, m), 2.5);  // t_ice = z - a_ice
  m.valid = false;
  EXPECT_DOUBLE_EQ(floe::runtime::ice_draft(s, m), 0.0);  // ice beyond range: above the surface here
  const auto c = floe::runtime::make_constraints(s, std::nullopt, std::nullopt);
  EXPECT_DOUBLE_EQ(c.min_clearance, s.min_clearance + s.clearance_margin);
}

TEST(PlannerLink, YawedRidgeIsContainedInItsAxisAlignedReplacement) {
  PlannerSettings s;
  s.ridge_margin = 0.0;
  floe_msgs::ridge_detections_t r{};
  r.num_ridges = 1;
  r.id = {0};
  r.center = {{100, 100, 0}};
  r.semi_axes = {{75, 7.5, 15}};
  r.yaw = {0.6};
  const auto c = floe::runtime::make_constraints(s, std::nullopt, r);
  ASSERT_EQ(c.ridges.size(), 1u);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d u(n(rng), n(rng), n(rng));
    u.normalize();
    const Eigen::Vector3d local(75 * u.x(), 7.5 * u.y(), 15 * u.z());  // on the yawed ridge's surface
    const double cy = std::cos(0.6), sy = std::sin(0.6);
    const Eigen::Vector3d p(100 + cy * local.x() - sy * local.y(), 100 + sy * local.x() + cy * local.y(), local.z());
    ASSERT_LE(c.ridges[0].level(p), 1.0 + 1e-12) << "a point of the ridge is outside the planners' ellipsoid";
  }
}

TEST(PlannerLink, PlanMessagesRoundTrip) {
  floe::planning::Plan p;
  p.t0 = 12.5;
  p.dt = 2.0;
  p.initial_state << 1, 2, 3, 0.1, 0.2;
  p.inputs = floe::planning::InputMatrix::Random(3, 4);
  p.states = floe::planning::StateMatrix::Random(5, 4);
  const auto q = floe::runtime::from_message(floe::runtime::to_message(p, "ltp"));
  EXPECT_EQ(q.t0, p.t0);
  EXPECT_EQ(q.initial_state, p.initial_state);
  EXPECT_TRUE(q.inputs == p.inputs);
  EXPECT_TRUE(q.states == p.states);
}

TEST(PlannerLink, PlannerBlockErrors) {
  auto doc = floe::core::ConfigDocument::from_string("planner: {bounds: {u: [3, 2]}}", "p.yaml");
  PlannerSettings s;
  try {
    floe::runtime::load_planner_settings(doc.section("planner"), s);
    FAIL();
  } catch (const floe::core::ConfigError& e) {
    EXPECT_STREQ(e.what(), "p.yaml: planner.bounds.u: expected [lo, hi] with lo <= hi, got a sequence of 2");
  }
  auto lm = floe::core::ConfigDocument::from_string("planner: {kind: lawnmower, lawnmower: {depths: []}}", "p.yaml");
  EXPECT_THROW(floe::runtime::load_planner_settings(lm.section("planner"), s), floe::core::ConfigError);
}
