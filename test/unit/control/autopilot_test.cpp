// Autopilot signs, limits and feedforward, without the vehicle model.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/control/autopilot.hpp"
#include "floe/core/angles.hpp"

using floe::control::Autopilot;
using floe::control::AutopilotGains;
using floe::control::GuidanceOutput;
using floe::core::ActuatorCommand;
using floe::core::deg_to_rad;
using floe::core::MotionState;

namespace {

MotionState cruising(double u, double theta, double psi) {
  MotionState s;
  s.nu(0) = u;
  s.eta(4) = theta;
  s.eta(5) = psi;
  return s;
}

GuidanceOutput desired(double speed, double pitch, double heading) {
  GuidanceOutput d;
  d.speed = speed;
  d.pitch = pitch;
  d.heading = heading;
  return d;
}

}  // namespace

TEST(Autopilot, PitchUpNeedsNegativeSternPlane) {
  Autopilot ap;
  // θ_d above θ: nose up wanted; δ_s > 0 is nose DOWN, so the command is < 0.
  // (2°: small enough not to saturate the fins.)
  const ActuatorCommand up = ap.update(cruising(2, 0, 0), desired(2, deg_to_rad(2), 0), 0.05);
  EXPECT_LT(up.stern_rad, 0.0);
  const AutopilotGains g;
  const double trim = g.pitch_feedforward * std::sin(deg_to_rad(2)) / (2.0 * 2.0);
  EXPECT_NEAR(up.stern_rad, -(trim + g.pitch.kp * deg_to_rad(2) + g.pitch.ki * deg_to_rad(2) * 0.05), 1e-12);
  ap.reset();
  EXPECT_GT(ap.update(cruising(2, 0, 0), desired(2, deg_to_rad(-5), 0), 0.05).stern_rad, 0.0);
}

TEST(Autopilot, PitchFeedforwardHoldsTheRestoringMoment) {
  AutopilotGains g;
  g.pitch.kp = g.pitch.ki = g.pitch.kd = 0.0;  // feedforward alone
  Autopilot ap(g);
  // At θ = θ_d = −10° and 2 m/s: δ_s = c_θ sin(10°)/4 = 0.0692 rad (4.0°) nose down.
  const ActuatorCommand c = ap.update(cruising(2, deg_to_rad(-10), 0), desired(2, deg_to_rad(-10), 0), 0.05);
  EXPECT_NEAR(c.stern_rad, 1.5934 * std::sin(deg_to_rad(10)) / 4.0, 1e-12);
  EXPECT_NEAR(floe::core::rad_to_deg(c.stern_rad), 3.96, 0.01);
  // The fin moment grows with u²: half the speed, four times the angle; below
  // feedforward_speed_min (1 m/s) it stops growing.
  EXPECT_NEAR(ap.update(cruising(1, 0, 0), desired(1, deg_to_rad(-3), 0), 0.05).stern_rad,
              1.5934 * std::sin(deg_to_rad(3)), 1e-12);
  EXPECT_NEAR(ap.update(cruising(0.2, 0, 0), desired(1, deg_to_rad(-3), 0), 0.05).stern_rad,
              1.5934 * std::sin(deg_to_rad(3)), 1e-12);
  // It goes through the saturation.
  EXPECT_DOUBLE_EQ(ap.update(cruising(0.2, 0, 0), desired(1, deg_to_rad(-15), 0), 0.05).stern_rad, deg_to_rad(15));
}

TEST(Autopilot, HeadingErrorToStarboardGivesPositiveRudder) {
  Autopilot ap;
  EXPECT_GT(ap.update(cruising(2, 0, 0), desired(2, 0, deg_to_rad(10)), 0.05).rudder_rad, 0.0);
  ap.reset();
  EXPECT_LT(ap.update(cruising(2, 0, 0), desired(2, 0, deg_to_rad(-10)), 0.05).rudder_rad, 0.0);
  // Across ±π: from ψ = 179° to ψ_d = −179° is 2° to starboard. ψ from the
  // model is unwrapped: 179° + 4·360° is the same heading.
  ap.reset();
  const ActuatorCommand across =
      ap.update(cruising(2, 0, deg_to_rad(179.0 + 4 * 360.0)), desired(2, 0, deg_to_rad(-179.0)), 0.05);
  EXPECT_GT(across.rudder_rad, 0.0);
  EXPECT_LT(across.rudder_rad, deg_to_rad(6.0));
}

TEST(Autopilot, RatesDampThroughTheDerivativeOnMeasurement) {
  Autopilot ap;
  MotionState s = cruising(2, 0, 0);
  s.nu(4) = 0.1;  // q > 0: nose rising → the pitch loop pushes nose down (δ_s > 0)
  s.nu(5) = 0.1;  // r > 0: turning to starboard → rudder to port (δ_r < 0)
  const ActuatorCommand c = ap.update(s, desired(2, 0, 0), 0.05);
  EXPECT_NEAR(c.stern_rad, AutopilotGains::default_pitch_gains().kd * 0.1, 1e-12);
  EXPECT_NEAR(c.rudder_rad, -AutopilotGains::default_heading_gains().kd * 0.1, 1e-12);
}

TEST(Autopilot, SpeedFeedforwardFollowsTheSteadySpeedMap) {
  Autopilot ap;
  // At the desired speed the first command is the map: 2 m/s ≈ 1194.7 rpm (spec §9: 1200 rpm → 2.0093 m/s).
  const ActuatorCommand c = ap.update(cruising(2, 0, 0), desired(2, 0, 0), 0.05);
  EXPECT_NEAR(c.rpm, 2.0 * 1000.0 / 1.6741, 1e-9);
  EXPECT_NEAR(c.rpm, 1200.0 * 2.0 / 2.0093, 2.0);
}

TEST(Autopilot, CommandsStayWithinTheLimits) {
  AutopilotGains g;
  g.fin_limit = deg_to_rad(12.0);
  g.rpm_max = 1400;
  Autopilot ap(g);
  for (int k = 0; k < 200; ++k) {
    const ActuatorCommand c = ap.update(cruising(0.5, 0, 0), desired(3.0, deg_to_rad(40), deg_to_rad(170)), 0.05);
    EXPECT_LE(std::abs(c.stern_rad), deg_to_rad(12.0) + 1e-15);
    EXPECT_LE(std::abs(c.rudder_rad), deg_to_rad(12.0) + 1e-15);
    EXPECT_LE(c.rpm, 1400.0);
  }
  EXPECT_DOUBLE_EQ(ap.update(cruising(0.5, 0, 0), desired(3.0, deg_to_rad(40), deg_to_rad(170)), 0.05).rpm, 1400);
  // Far too fast: the propeller stops, it never reverses.
  Autopilot slow(g);
  EXPECT_DOUBLE_EQ(slow.update(cruising(2.5, 0, 0), desired(0.0, 0, 0), 0.05).rpm, 0.0);
}
