// The closed-loop envelope (floe/control/envelope.hpp) on the spec's model
// with the tuned guidance and autopilot, and the planner bounds it derives.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/control/envelope.hpp"

namespace floe::control {
namespace {

using floe::core::deg_to_rad;
using floe::core::rad_to_deg;
namespace fv = floe::vehicle;

// The paper mission's integrator (config/under_ice.yaml).
fv::IntegratorOptions options() {
  fv::IntegratorOptions o;
  o.method = fv::IntegratorOptions::Method::Adams;
  o.rtol = o.atol = 1e-6;
  return o;
}

// One envelope for the whole suite (it costs a few seconds).
const ClosedLoopEnvelope& envelope() {
  static const ClosedLoopEnvelope env = [] {
    ClosedLoopOptions o;
    o.speeds = {1.0, 1.5, 2.5};
    return closed_loop_envelope(fv::Remus100{}, options(), GuidanceParams{}, AutopilotGains{}, o);
  }();
  return env;
}

TEST(ClosedLoopEnvelope, FullRudderYawRateAgreesWithTheOpenLoopTurn) {
  const ClosedLoopEnvelope& env = envelope();
  const fv::Remus100 model;
  const fv::TurnPoint open = fv::steady_turn(model, options(), 2.0, deg_to_rad(15.0), fv::OpenLoopOptions{});
  // Speed held at 2 m/s (the open-loop turn slows a little): within 5 %.
  EXPECT_NEAR(env.planned.speed, 2.0, 1e-12);
  EXPECT_NEAR(env.planned.turn_speed, 2.0, 0.02);
  EXPECT_NEAR(env.planned.max_yaw_rate, open.yaw_rate, 0.05 * open.yaw_rate);
  EXPECT_GT(env.planned.turn_rpm, fv::rpm_for_speed(model, 2.0));  // the speed loop pays for the turn's drag
}

TEST(ClosedLoopEnvelope, TurnsTightenAndPitchAuthorityGrowsWithSpeed) {
  // The fin moment grows with U^2 while the model's linear yaw damping does
  // not scale with speed, so the full-rudder radius U/r shrinks with speed.
  const auto& g = envelope().speeds;
  ASSERT_EQ(g.size(), 3u);
  for (std::size_t i = 1; i < g.size(); ++i) {
    EXPECT_LT(g[i].min_radius, g[i - 1].min_radius);
    EXPECT_GT(g[i].max_yaw_rate, g[i - 1].max_yaw_rate);
    EXPECT_GE(g[i].max_pitch, g[i - 1].max_pitch);
  }
  // At 1 m/s the stern planes cannot hold the guidance's 15 deg: z_g W sin(theta) =
  // 0.8 * 4.776 * u^2 * 15 deg gives ~9.5 deg (hull lift adds a little).
  EXPECT_TRUE(g[0].pitch_fin_limited);
  EXPECT_GT(rad_to_deg(g[0].max_pitch), 7.0);
  EXPECT_LT(rad_to_deg(g[0].max_pitch), 15.0);
}

TEST(ClosedLoopEnvelope, BoundsFollowTheStatedRule) {
  const ClosedLoopEnvelope& env = envelope();
  const PlannerBounds& b = env.bounds;
  EXPECT_DOUBLE_EQ(b.margin, 0.8);
  EXPECT_DOUBLE_EQ(b.r, 0.8 * env.planned.max_yaw_rate);
  EXPECT_DOUBLE_EQ(b.q, 0.8 * env.pitch_rate.q_unsaturated);
  // At 2 m/s the fins hold far more than 15 deg: the guidance limit sets theta.
  EXPECT_TRUE(b.theta_from_guidance);
  EXPECT_DOUBLE_EQ(b.theta, GuidanceParams{}.pitch_limit);
  // The paper's 8.6 deg/s is beyond what the vehicle turns at 2 m/s.
  EXPECT_LT(rad_to_deg(b.r), 8.6);
  EXPECT_GT(rad_to_deg(b.r), 3.0);
  EXPECT_GT(b.q, 0.0);
  // u range: 80 % of 1525 rpm ~ 2.04 m/s; the theta bound needs roughly 1.3-1.6 m/s.
  EXPECT_NEAR(b.u_max, fv::speed_for_rpm(fv::Remus100{}, 0.8 * 1525.0), 1e-9);
  EXPECT_GT(b.u_min, 1.0);
  EXPECT_LT(b.u_min, 2.0);
}

TEST(ClosedLoopEnvelope, TimeConstantsArePositiveAndPlausible) {
  const ClosedLoopEnvelope& env = envelope();
  ASSERT_TRUE(env.turn.fit.valid);
  EXPECT_GT(env.turn.fit.time_constant, 0.3);
  EXPECT_LT(env.turn.fit.time_constant, 5.0);
  ASSERT_TRUE(env.pitch_rate.fit.valid);
  EXPECT_GT(env.pitch_rate.fit.time_constant, 0.05);
  EXPECT_LT(env.pitch_rate.fit.time_constant, 3.0);
  ASSERT_TRUE(env.yoyo.fit.valid);
  EXPECT_GT(env.yoyo.fit.time_constant, 0.1);
  EXPECT_LT(env.yoyo.fit.time_constant, 10.0);
  // The ramp at the recommended q is flown without reaching the stern limit.
  EXPECT_LT(env.pitch_rate.max_stern, AutopilotGains{}.fin_limit - 1e-3);
}

TEST(ClosedLoopEnvelope, RecommendedTurnIsFlownTheTableOneTurnIsNot) {
  const ClosedLoopEnvelope& env = envelope();
  // The tightest turn the bounds allow, entered from a straight line: the
  // rudder keeps authority and the vehicle stays within the 3 m max.
  EXPECT_NEAR(env.turn.radius, 2.0 / env.bounds.r, 1e-9);
  EXPECT_LT(env.turn.max_rudder, AutopilotGains{}.fin_limit - 1e-3);
  EXPECT_EQ(env.turn.rudder_saturated, 0.0);
  EXPECT_LT(env.turn.max_error, 3.0);
  EXPECT_GT(env.turn.along_lag, 0.0);  // behind the reference, not ahead
  // Turning level at the bound does not work the stern planes.
  EXPECT_LE(env.turn.stern_sign_changes_per_min, 6.0);
  // The paper's 8.6 deg/s at 2 m/s: beyond the full-rudder rate, so the
  // rudder saturates and the vehicle falls off the circle.
  const TurnTracking table1 = turn_tracking(fv::Remus100{}, options(), GuidanceParams{}, AutopilotGains{}, 2.0,
                                            deg_to_rad(8.6), ClosedLoopOptions{});
  EXPECT_GT(table1.rudder_saturated, 0.5);
  EXPECT_GT(table1.max_error, 2.0 * env.turn.max_error);
}

TEST(ClosedLoopEnvelope, YoyoAtThePitchBoundHasNoSternChatter) {
  const YoyoTracking& y = envelope().yoyo;
  EXPECT_DOUBLE_EQ(y.pitch, envelope().bounds.theta);
  EXPECT_LT(y.max_error, 3.0);
  // Two reversals per yo-yo period are the manoeuvre itself; the limit is 6 per minute.
  EXPECT_LE(y.stern_sign_changes_per_min, 6.0);
}

TEST(ClosedLoopEnvelope, RejectsBadOptions) {
  ClosedLoopOptions o;
  o.margin = 0.0;
  EXPECT_THROW(closed_loop_envelope(fv::Remus100{}, options(), {}, {}, o), std::invalid_argument);
  o = ClosedLoopOptions{};
  o.planned_speed_lo = 3.0;
  o.planned_speed_hi = 3.0;
  EXPECT_THROW(closed_loop_envelope(fv::Remus100{}, options(), {}, {}, o), std::invalid_argument);
  o = ClosedLoopOptions{};
  o.speeds = {2.0, 2.7};
  EXPECT_THROW(closed_loop_envelope(fv::Remus100{}, options(), {}, {}, o), std::invalid_argument);
}

}  // namespace
}  // namespace floe::control
