// Safety monitor: scripted runs with analytic crossing times.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "floe/core/angles.hpp"
#include "floe/world/safety.hpp"

using namespace floe::world;

namespace {

constexpr double kDt = 0.05;  // the simulator's 20 Hz tick

World flat_world(double draft, bool with_ridges) {
  World w;
  w.ice = IceCanopy::flat(w.box, 2.0, draft);
  if (with_ridges) w.ridges = paper_ridges();
  return w;
}

// Runs the monitor on p(t) at t = k dt, k = 0..n, collecting every event.
std::vector<SafetyEvent> run(SafetyMonitor& m, const std::function<Eigen::Vector3d(double)>& path, int n) {
  std::vector<SafetyEvent> all;
  for (int k = 0; k <= n; ++k) {
    const double t = k * kDt;
    for (auto& e : m.check(t, path(t))) all.push_back(e);
  }
  return all;
}

// Time at which ridge 0 of the paper (centre [100, 100, 0], b = 7.5, c = 15)
// is entered by the line x = 100, z = 8, y = 50 + 2 t: its half-width at depth
// z is b sqrt(1 - (z / c)^2).
const double kHalfWidth = 7.5 * std::sqrt(1.0 - (8.0 / 15.0) * (8.0 / 15.0));
const double kEntry = (100.0 - kHalfWidth - 50.0) / 2.0;
const double kExit = (100.0 + kHalfWidth - 50.0) / 2.0;

}  // namespace

TEST(SafetyMonitor, StraightRunIntoARidgeRaisesOneCollision) {
  const World w = flat_world(1.0, true);  // clearance 7 m: no warning on the way
  SafetyMonitor m(w);
  const auto events = run(m, [](double t) { return Eigen::Vector3d(100.0, 50.0 + 2.0 * t, 8.0); }, 1200);
  ASSERT_EQ(events.size(), 2u);
  const SafetyEvent& hit = events[0];
  EXPECT_EQ(hit.kind, SafetyEventKind::CollisionRidge);
  EXPECT_FALSE(hit.cleared);
  EXPECT_EQ(hit.ridge, 0);
  EXPECT_GE(hit.t_s, kEntry);  // the first tick at which it held
  EXPECT_LT(hit.t_s, kEntry + kDt);
  EXPECT_NEAR(hit.t_cross_s, kEntry, 1e-9);
  EXPECT_LT(hit.value, 1.0);
  EXPECT_NE(hit.text.find("ridge 0"), std::string::npos);
  const SafetyEvent& out = events[1];
  EXPECT_EQ(out.kind, SafetyEventKind::CollisionRidge);
  EXPECT_TRUE(out.cleared);
  EXPECT_NEAR(out.t_cross_s, kExit, 1e-9);

  const SafetyStats& s = m.stats();
  EXPECT_EQ(s.ridge_collisions, 1);
  EXPECT_EQ(s.ice_collisions + s.clearance_warnings + s.box_exits, 0);
  EXPECT_NEAR(s.min_ridge_value, (8.0 / 15.0) * (8.0 / 15.0), 1e-12);  // on the axis, y = 100 at t = 25 s
  EXPECT_NEAR(s.t_min_ridge_value_s, 25.0, 1e-9);
  EXPECT_EQ(s.min_ridge_index, 0);
  EXPECT_NEAR(s.time_in_collision_s, kExit - kEntry, kDt);
  EXPECT_DOUBLE_EQ(s.min_clearance_m, 7.0);
  EXPECT_EQ(s.checks, 1201);
}

TEST(SafetyMonitor, WithoutClearedEventsOnlyTheStart) {
  const World w = flat_world(1.0, true);
  SafetyConfig cfg;
  cfg.report_cleared = false;
  cfg.refine_iterations = 0;
  SafetyMonitor m(w, cfg);
  const auto events = run(m, [](double t) { return Eigen::Vector3d(100.0, 50.0 + 2.0 * t, 8.0); }, 1200);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].t_cross_s, events[0].t_s);
}

TEST(SafetyMonitor, DriftingRidgeHitsAStationaryVehicle) {
  World w = flat_world(1.0, true);
  w.ridges[0].drift = {0.0, 0.5};  // the ridge moves east at 0.5 m/s
  SafetyMonitor m(w);
  const auto events = run(m, [](double) { return Eigen::Vector3d(100.0, 120.0, 8.0); }, 1000);
  ASSERT_GE(events.size(), 1u);
  const double entry = (20.0 - kHalfWidth) / 0.5;
  EXPECT_EQ(events[0].kind, SafetyEventKind::CollisionRidge);
  EXPECT_NEAR(events[0].t_cross_s, entry, 1e-9);
  EXPECT_GE(events[0].t_s, entry);
  EXPECT_LT(events[0].t_s, entry + kDt);
  EXPECT_EQ(m.stats().ridge_collisions, 1);
}

TEST(SafetyMonitor, DipBelowTheClearanceRaisesOneWarning) {
  const World w = flat_world(2.0, false);
  SafetyMonitor m(w);
  // z = 10 - 4 sin(pi t / 20): clearance z - 2 < 5 while sin > 0.75.
  const auto path = [](double t) {
    return Eigen::Vector3d(20.0 + t, 20.0, 10.0 - 4.0 * std::sin(floe::core::kPi * t / 20.0));
  };
  const auto events = run(m, path, 400);
  const double t_in = 20.0 / floe::core::kPi * std::asin(0.75), t_out = 20.0 - t_in;
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, SafetyEventKind::ClearanceWarning);
  EXPECT_FALSE(events[0].cleared);
  EXPECT_GE(events[0].t_s, t_in);
  EXPECT_LT(events[0].t_s, t_in + kDt);
  EXPECT_NEAR(events[0].t_cross_s, t_in, 1e-4);  // linear interpolation of a smooth path between ticks
  EXPECT_LT(events[0].value, 5.0);
  EXPECT_TRUE(events[1].cleared);
  EXPECT_NEAR(events[1].t_cross_s, t_out, 1e-4);
  const SafetyStats& s = m.stats();
  EXPECT_EQ(s.clearance_warnings, 1);
  EXPECT_EQ(s.ice_collisions, 0);
  EXPECT_NEAR(s.min_clearance_m, 4.0, 1e-12);
  EXPECT_NEAR(s.t_min_clearance_s, 10.0, 1e-9);
  EXPECT_NEAR(s.time_in_warning_s, t_out - t_in, kDt);
  EXPECT_TRUE(std::isinf(s.min_ridge_value));
}

TEST(SafetyMonitor, RisingIntoTheIce) {
  const World w = flat_world(2.0, false);
  SafetyMonitor m(w);
  // z = 10 - 0.5 t: warning below z = 7 (t = 6 s), contact at z = 2 (t = 16 s).
  const auto events = run(m, [](double t) { return Eigen::Vector3d(50.0, 50.0, 10.0 - 0.5 * t); }, 380);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, SafetyEventKind::ClearanceWarning);
  EXPECT_NEAR(events[0].t_cross_s, 6.0, 1e-9);
  EXPECT_EQ(events[1].kind, SafetyEventKind::CollisionIce);
  EXPECT_NEAR(events[1].t_cross_s, 16.0, 1e-9);
  EXPECT_NEAR(events[1].t_s, 16.0, kDt);
  EXPECT_LE(events[1].value, 0.0);
  EXPECT_EQ(m.stats().ice_collisions, 1);
  EXPECT_TRUE(m.in_collision());
  EXPECT_TRUE(m.in_warning());
}

TEST(SafetyMonitor, OpenWaterSurfaceIsABoxExitNotAnIceCollision) {
  const World w = flat_world(0.0, false);
  SafetyMonitor m(w);
  // Starts 3 m deep (already in warning: the first check opens it), surfaces at t = 3 s.
  const auto events = run(m, [](double t) { return Eigen::Vector3d(50.0, 50.0, 3.0 - t); }, 80);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, SafetyEventKind::ClearanceWarning);
  EXPECT_EQ(events[0].t_s, 0.0);
  EXPECT_EQ(events[1].kind, SafetyEventKind::LeftBox);
  EXPECT_NEAR(events[1].t_cross_s, 3.0, 1e-9);
  EXPECT_EQ(m.stats().ice_collisions, 0);
}

TEST(SafetyMonitor, LeavingTheBox) {
  World w;  // no ice, no ridges
  SafetyMonitor m(w);
  const auto events = run(m, [](double t) { return Eigen::Vector3d(290.0 + t, 150.0, 10.0); }, 400);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, SafetyEventKind::LeftBox);
  EXPECT_GT(events[0].t_s, 10.0);  // x = 300 is on the face, still inside
  EXPECT_LE(events[0].t_s, 10.0 + kDt + 1e-12);
  EXPECT_NEAR(events[0].t_cross_s, 10.0, 1e-9);
  EXPECT_NEAR(events[0].value, events[0].t_s - 10.0, 1e-9);  // distance outside
  EXPECT_EQ(m.stats().box_exits, 1);
  EXPECT_NEAR(m.stats().time_outside_box_s, 10.0, kDt + 1e-9);
  EXPECT_TRUE(m.outside_box());
  EXPECT_STREQ(to_string(events[0].kind), "left_box");
}

TEST(SafetyMonitor, FirstCheckInsideARidgeOpensTheEpisode) {
  const World w = flat_world(1.0, true);
  SafetyMonitor m(w);
  const auto events = m.check(2.0, {150.0, 200.0, 6.0});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ridge, 1);
  EXPECT_EQ(events[0].t_s, 2.0);
  EXPECT_EQ(events[0].t_cross_s, 2.0);
  EXPECT_TRUE(m.check(2.05, {150.0, 200.0, 6.0}).empty());
}

TEST(SafetyMonitor, TimeMustIncrease) {
  const World w = flat_world(1.0, false);
  SafetyMonitor m(w);
  m.check(1.0, {10, 10, 10});
  EXPECT_THROW(m.check(1.0, {10, 10, 10}), std::invalid_argument);
  EXPECT_THROW(m.check(0.5, {10, 10, 10}), std::invalid_argument);
}
