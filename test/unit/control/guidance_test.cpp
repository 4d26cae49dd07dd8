#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "floe/control/guidance.hpp"
#include "floe/core/angles.hpp"

using floe::control::ConstantBearingGuidance;
using floe::control::GuidanceOutput;
using floe::control::GuidanceParams;
using floe::core::deg_to_rad;
using Eigen::Vector3d;

namespace {

bool finite(const GuidanceOutput& g) {
  return g.v_desired.allFinite() && std::isfinite(g.speed) && std::isfinite(g.pitch) && std::isfinite(g.heading);
}

}  // namespace

TEST(Guidance, HorizontalErrorHandComputed) {
  ConstantBearingGuidance g;  // U_a,max = 1, Δ = 5
  // p̃ = [3, 4, 0]: sqrt(9 + 16 + 25) = sqrt(50) = 7.0710678118654755.
  const GuidanceOutput out = g.update({23, 24, 12}, {20, 20, 12}, {2, 0, 0}, 0.0);
  EXPECT_NEAR(out.position_error.x(), 3.0, 1e-15);
  EXPECT_NEAR(out.position_error.y(), 4.0, 1e-15);
  EXPECT_NEAR(out.v_desired.x(), 2.0 - 3.0 / 7.0710678118654755, 1e-14);  // 1.5757359312880714
  EXPECT_NEAR(out.v_desired.y(), -4.0 / 7.0710678118654755, 1e-14);      // -0.565685424949238
  EXPECT_NEAR(out.v_desired.z(), 0.0, 1e-15);
  EXPECT_NEAR(out.speed, std::hypot(1.5757359312880714, 0.565685424949238), 1e-12);
  EXPECT_NEAR(out.heading, std::atan2(-0.565685424949238, 1.5757359312880714), 1e-12);  // −19.75°
  EXPECT_NEAR(out.pitch, 0.0, 1e-15);
  EXPECT_FALSE(out.heading_held);
}

TEST(Guidance, VehicleAboveTheReferencePitchesDown) {
  ConstantBearingGuidance g;
  // Vehicle 2 m shallower than the reference: p̃_z = −2, sqrt(4 + 25) = 5.385164807134504.
  const GuidanceOutput out = g.update({0, 0, 10}, {0, 0, 12}, {2, 0, 0}, 0.0);
  const double vz = 2.0 / 5.385164807134504;  // descend: z is down
  EXPECT_NEAR(out.v_desired.z(), vz, 1e-14);
  EXPECT_NEAR(out.pitch, -std::atan(vz / 2.0), 1e-14);  // −10.52°: nose down
  EXPECT_LT(out.pitch, 0.0);
  EXPECT_NEAR(out.speed, std::hypot(2.0, vz), 1e-14);
  EXPECT_NEAR(out.heading, 0.0, 1e-15);
}

TEST(Guidance, ApproachSpeedSaturatesAtUaMax) {
  GuidanceParams p;
  p.approach_speed_max = 0.7;
  ConstantBearingGuidance g(p);
  const GuidanceOutput far = g.update({1000, -2000, 50}, {0, 0, 10}, {0, 0, 0}, 0.0);
  EXPECT_NEAR(far.speed, 0.7, 1e-5);  // |p̃| ≫ Δ: U_a,max·|p̃|/sqrt(|p̃|²+Δ²) → U_a,max
  // Toward the target: v_d is antiparallel to p̃.
  EXPECT_NEAR(far.v_desired.normalized().dot(-far.position_error.normalized()), 1.0, 1e-12);
  const GuidanceOutput at_target = g.update({0, 0, 10}, {0, 0, 10}, {1.5, 0.5, 0}, 0.0);
  EXPECT_NEAR((at_target.v_desired - Vector3d(1.5, 0.5, 0)).norm(), 0.0, 1e-15);  // p̃ = 0: v_d = v̌
}

TEST(Guidance, PitchIsClampedToTheLimit) {
  ConstantBearingGuidance g;  // 15°
  // Reference 40 m below with slow horizontal motion: geometric pitch ≈ −80°.
  const GuidanceOutput out = g.update({0, 0, 0}, {0, 0, 40}, {0.2, 0, 0}, 0.0);
  EXPECT_NEAR(out.pitch, -deg_to_rad(15.0), 1e-15);
}

TEST(Guidance, VerticalVelocityHoldsHeadingWithoutNaN) {
  ConstantBearingGuidance g(GuidanceParams{}, 0.7);
  // Before any horizontal velocity: the initial heading.
  GuidanceOutput out = g.update({5, 5, 10}, {5, 5, 11}, {0, 0, 0.5}, 0.05);
  ASSERT_TRUE(finite(out));
  EXPECT_TRUE(out.heading_held);
  EXPECT_DOUBLE_EQ(out.heading, 0.7);
  EXPECT_DOUBLE_EQ(out.pitch, -deg_to_rad(15.0));  // descending straight down: −90° clamped, nose down
  EXPECT_DOUBLE_EQ(out.v_desired.x(), 0.0);

  // A horizontal step sets the heading; a later vertical one keeps it.
  out = g.update({0, 0, 10}, {0, 0, 10}, {0, -1, 0}, 0.05);
  EXPECT_NEAR(out.heading, -floe::core::kPi / 2, 1e-15);
  out = g.update({0, 0, 12}, {0, 0, 10}, {0, 0, -0.3}, 0.05);  // climbing straight up
  ASSERT_TRUE(finite(out));
  EXPECT_NEAR(out.heading, -floe::core::kPi / 2, 1e-15);
  EXPECT_GT(out.pitch, deg_to_rad(14.0));  // nose up (plus a little integral)

  // v_d exactly zero.
  g.reset(0.3);
  out = g.update({1, 2, 3}, {1, 2, 3}, {0, 0, 0}, 0.0);
  ASSERT_TRUE(finite(out));
  EXPECT_DOUBLE_EQ(out.speed, 0.0);
  EXPECT_DOUBLE_EQ(out.pitch, 0.0);
  EXPECT_DOUBLE_EQ(out.heading, 0.3);
}

TEST(Guidance, TinyHorizontalVelocityBelowThresholdIsHeld) {
  GuidanceParams p;
  p.min_horizontal_speed = 1e-3;
  ConstantBearingGuidance g(p, 1.0);
  const GuidanceOutput out = g.update({0, 0, 0}, {0, 0, 0}, {-1e-4, 1e-4, 0.2}, 0.0);
  EXPECT_TRUE(out.heading_held);
  EXPECT_DOUBLE_EQ(out.heading, 1.0);
  const GuidanceOutput moving = g.update({0, 0, 0}, {0, 0, 0}, {-2e-3, 0, 0.2}, 0.0);
  EXPECT_FALSE(moving.heading_held);
  EXPECT_NEAR(moving.heading, floe::core::kPi, 1e-15);
}

TEST(Guidance, DepthIntegralHasTheRestoringSignAndSaturates) {
  GuidanceParams p;  // κ_i = 0.003, limit 5°
  ConstantBearingGuidance g(p);
  // Vehicle 1 m deeper than a level reference: I grows positive (nose up).
  const Vector3d v_ref(2, 0, 0);
  GuidanceOutput out;
  for (int k = 0; k < 100; ++k) out = g.update({0, 0, 13}, {0, 0, 12}, v_ref, 0.05);
  EXPECT_NEAR(out.pitch_integral, 0.003 * 1.0 * 5.0, 1e-12);  // κ_i · p̃_z · t
  const double geometric = std::atan(1.0 / std::sqrt(1.0 + 25.0) / 2.0);  // climb: v_z = −1/sqrt(26)
  EXPECT_NEAR(out.pitch, geometric + 0.015, 1e-12);

  // Held long enough the integral stops at its limit.
  for (int k = 0; k < 20000; ++k) out = g.update({0, 0, 13}, {0, 0, 12}, v_ref, 0.05);
  EXPECT_NEAR(out.pitch_integral, deg_to_rad(5.0), 1e-15);
  // It unwinds as soon as the error changes sign (no delay beyond κ_i).
  out = g.update({0, 0, 11}, {0, 0, 12}, v_ref, 0.05);
  EXPECT_NEAR(out.pitch_integral, deg_to_rad(5.0) - 0.003 * 0.05, 1e-15);

  // Shallower than the reference: negative integral.
  g.reset();
  for (int k = 0; k < 100; ++k) out = g.update({0, 0, 11}, {0, 0, 12}, v_ref, 0.05);
  EXPECT_NEAR(out.pitch_integral, -0.015, 1e-12);
  g.reset();
  EXPECT_DOUBLE_EQ(g.pitch_integral(), 0.0);
}

TEST(Guidance, IntegratesOnlyInsideTheIntegralZone) {
  GuidanceParams p;
  p.integral_zone = 1.0;
  ConstantBearingGuidance g(p);
  // 2 m too deep: a depth transient, not a slip bias; no integration.
  for (int k = 0; k < 100; ++k) g.update({0, 0, 14}, {0, 0, 12}, {2, 0, 0}, 0.05);
  EXPECT_DOUBLE_EQ(g.pitch_integral(), 0.0);
  // 0.5 m too deep: integrates.
  for (int k = 0; k < 100; ++k) g.update({0, 0, 12.5}, {0, 0, 12}, {2, 0, 0}, 0.05);
  EXPECT_NEAR(g.pitch_integral(), 0.003 * 0.5 * 5.0, 1e-12);
  p.integral_zone = 0.0;
  EXPECT_THROW(ConstantBearingGuidance{p}, std::invalid_argument);
}

TEST(Guidance, IntegralDoesNotWindUpWhilePitchIsSaturated) {
  GuidanceParams p;
  p.integral_zone = 100.0;  // so that only the pitch-limit condition holds the integral
  ConstantBearingGuidance g(p);
  // 20 m too deep: the geometric pitch (≈ +44°) is already beyond the 15° limit.
  GuidanceOutput out;
  for (int k = 0; k < 2000; ++k) out = g.update({0, 0, 32}, {0, 0, 12}, {1, 0, 0}, 0.05);
  EXPECT_DOUBLE_EQ(out.pitch, deg_to_rad(15.0));
  EXPECT_DOUBLE_EQ(out.pitch_integral, 0.0);
  // Back near the reference the pitch is not biased by stored integral.
  out = g.update({0, 0, 12}, {0, 0, 12}, {1, 0, 0}, 0.05);
  EXPECT_NEAR(out.pitch, 0.0, 1e-15);
}

TEST(Guidance, RejectsBadInput) {
  GuidanceParams p;
  p.delta = 0.0;
  EXPECT_THROW(ConstantBearingGuidance{p}, std::invalid_argument);
  p = GuidanceParams{};
  p.pitch_limit = deg_to_rad(95);
  EXPECT_THROW(ConstantBearingGuidance{p}, std::invalid_argument);
  ConstantBearingGuidance g;
  EXPECT_THROW(g.update({0, 0, 0}, {0, 0, 0}, {1, 0, 0}, -0.1), std::invalid_argument);
}
