#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "floe/control/reference.hpp"
#include "floe/core/angles.hpp"

using floe::control::LawnmowerAxis;
using floe::control::Reference;
using floe::control::ReferenceKind;
using floe::control::ScriptedReference;
using floe::control::ScriptedReferenceSpec;
using floe::control::TurnDirection;
using floe::core::deg_to_rad;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// v̌ must be the time derivative of p̌ (central difference) wherever the path is smooth.
void expect_velocity_is_derivative(const ScriptedReference& ref, double t0, double t1, double step) {
  const double h = 1e-4;
  for (double t = t0; t <= t1; t += step) {
    const Vector3d fd = (ref.at(t + h).position - ref.at(t - h).position) / (2 * h);
    EXPECT_NEAR((fd - ref.at(t).velocity).norm(), 0.0, 1e-6) << "t = " << t;
  }
}

}  // namespace

TEST(ScriptedReference, LineFromTheCaseStudyStart) {
  ScriptedReferenceSpec s;  // line from [20, 20, 12], heading 45°, 2 m/s
  ScriptedReference ref(s);
  const Reference r = ref.at(10.0);
  const double d = 20.0 / std::sqrt(2.0);
  EXPECT_NEAR((r.position - Vector3d(20 + d, 20 + d, 12)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.velocity - Vector3d(std::sqrt(2.0), std::sqrt(2.0), 0)).norm(), 0.0, 1e-12);
  expect_velocity_is_derivative(ref, 0.1, 100, 7.3);
}

TEST(ScriptedReference, RestsBeforeStartTime) {
  ScriptedReferenceSpec s;
  s.start_time = 5.0;
  ScriptedReference ref(s);
  EXPECT_EQ(ref.at(2.0).position, s.start);
  EXPECT_EQ(ref.at(2.0).velocity, Vector3d::Zero());
  EXPECT_NEAR((ref.at(6.0).position - s.start).norm(), 2.0, 1e-12);
}

TEST(ScriptedReference, StarboardTurnKeepsRadiusAndIncreasesHeading) {
  ScriptedReferenceSpec s;
  s.kind = ReferenceKind::turn;
  s.radius = 100.0;
  ScriptedReference ref(s);
  // Centre 90° to starboard of the start heading 45°: bearing 135°.
  const Vector2d centre = s.start.head<2>() + 100.0 * Vector2d(std::cos(deg_to_rad(135)), std::sin(deg_to_rad(135)));
  double last_heading = s.heading;
  for (double t = 0; t < 400; t += 3.7) {
    const Reference r = ref.at(t);
    EXPECT_NEAR((r.position.head<2>() - centre).norm(), 100.0, 1e-9);
    EXPECT_DOUBLE_EQ(r.position.z(), 12.0);
    EXPECT_NEAR(r.velocity.norm(), 2.0, 1e-12);
    const double heading = std::atan2(r.velocity.y(), r.velocity.x());
    if (t > 0) {
      EXPECT_NEAR(floe::core::wrap_pi(heading - last_heading), 2.0 / 100.0 * 3.7, 1e-9);
    }
    last_heading = heading;
  }
  expect_velocity_is_derivative(ref, 0.1, 300, 11.1);
}

TEST(ScriptedReference, PortTurnFromCentre) {
  ScriptedReferenceSpec s;
  s.radius = 50.0;
  s.direction = TurnDirection::port;
  s.speed = 1.5;
  floe::control::turn_from_centre(s, Vector2d(150, 150), 8.0, deg_to_rad(-90.0));  // start due west of the centre
  EXPECT_NEAR((s.start - Vector3d(150, 100, 8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(floe::core::wrap_pi(s.heading - floe::core::kPi), 0.0, 1e-12);  // port (counter-clockwise): heading south
  ScriptedReference ref(s);
  const Reference r = ref.at(1.0);
  EXPECT_LT(r.velocity.x(), 0.0);  // going south
  EXPECT_GT(r.velocity.y(), 0.0);  // curving toward the centre (east)
  EXPECT_NEAR((ref.at(50.0 * 2 * floe::core::kPi / 1.5).position - s.start).norm(), 0.0, 1e-9);  // full circle
  expect_velocity_is_derivative(ref, 0.1, 200, 9.1);
}

TEST(ScriptedReference, DiveAtPitchThenLevelsAtTheDepthLimit) {
  ScriptedReferenceSpec s;
  s.kind = ReferenceKind::dive;
  s.pitch = deg_to_rad(-10.0);
  s.depth_max = 25.0;
  ScriptedReference ref(s);
  const double w = 2.0 * std::sin(deg_to_rad(10.0));  // 0.347 m/s down
  Reference r = ref.at(10.0);
  EXPECT_NEAR(r.position.z(), 12.0 + 10.0 * w, 1e-12);
  EXPECT_NEAR(r.velocity.z(), w, 1e-12);
  EXPECT_NEAR(r.velocity.norm(), 2.0, 1e-12);
  EXPECT_NEAR(-std::atan2(r.velocity.z(), r.velocity.head<2>().norm()), deg_to_rad(-10.0), 1e-12);
  const double t_level = 13.0 / w;
  r = ref.at(t_level + 20.0);
  EXPECT_NEAR(r.position.z(), 25.0, 1e-12);
  EXPECT_NEAR((r.velocity - 2.0 * Vector3d(std::cos(s.heading), std::sin(s.heading), 0)).norm(), 0.0, 1e-12);
  // Horizontal distance: U cos γ during the dive, U afterwards.
  EXPECT_NEAR((r.position.head<2>() - s.start.head<2>()).norm(), 2.0 * std::cos(deg_to_rad(10.0)) * t_level + 40.0,
              1e-9);
  expect_velocity_is_derivative(ref, 0.1, t_level - 0.1, 3.3);
  expect_velocity_is_derivative(ref, t_level + 0.1, t_level + 50, 3.3);

  s.pitch = deg_to_rad(8.0);  // climb to depth_min
  s.depth_min = 5.0;
  ScriptedReference climb(s);
  EXPECT_LT(climb.at(1.0).velocity.z(), 0.0);
  EXPECT_NEAR(climb.at(1000.0).position.z(), 5.0, 1e-12);
}

TEST(ScriptedReference, YoyoBouncesBetweenTheLimits) {
  ScriptedReferenceSpec s;
  s.kind = ReferenceKind::dive;
  s.pitch = deg_to_rad(-12.0);
  s.depth_min = 8.0;
  s.depth_max = 20.0;
  s.yoyo = true;
  ScriptedReference ref(s);
  const double w = 2.0 * std::sin(deg_to_rad(12.0));
  double zmin = 1e9, zmax = -1e9;
  int reversals = 0;
  double last_w = ref.at(0).velocity.z();
  for (double t = 0; t < 600; t += 0.5) {
    const Reference r = ref.at(t);
    zmin = std::min(zmin, r.position.z());
    zmax = std::max(zmax, r.position.z());
    EXPECT_NEAR(std::abs(r.velocity.z()), w, 1e-12);
    if (r.velocity.z() * last_w < 0) ++reversals;
    last_w = r.velocity.z();
  }
  EXPECT_GE(zmin, 8.0 - 1e-9);
  EXPECT_LE(zmax, 20.0 + 1e-9);
  EXPECT_LT(zmin, 8.5);
  EXPECT_GT(zmax, 19.5);
  // Unfolded depth ζ starts at 12 − 8 = 4 m and turns around at every multiple
  // of 12 m: (4 + 600 w) / 12 ≈ 21 turnarounds in 600 s.
  EXPECT_EQ(reversals, static_cast<int>((4.0 + 600 * w) / 12.0));
}

TEST(ScriptedReference, LawnmowerStaysInTheBoxAndIsContinuous) {
  ScriptedReferenceSpec s;
  s.kind = ReferenceKind::lawnmower;
  s.box_min = Vector2d(10, 20);
  s.box_max = Vector2d(110, 80);
  s.spacing = 20.0;
  s.depth = 9.0;
  ScriptedReference ref(s);
  // 4 legs of 80 m and 3 semicircles of radius 10.
  EXPECT_NEAR(ref.path_length(), 4 * 80.0 + 3 * floe::core::kPi * 10.0, 1e-9);
  const double t_end = ref.path_length() / 2.0;
  EXPECT_NEAR((ref.at(0).position - Vector3d(20, 20, 9)).norm(), 0.0, 1e-12);
  Vector3d last = ref.at(0).position;
  for (double t = 0.05; t < t_end + 20; t += 0.05) {
    const Reference r = ref.at(t);
    EXPECT_GE(r.position.x(), 10 - 1e-9);
    EXPECT_LE(r.position.x(), 110 + 1e-9);
    EXPECT_GE(r.position.y(), 20 - 1e-9);
    EXPECT_LE(r.position.y(), 80 + 1e-9);
    EXPECT_DOUBLE_EQ(r.position.z(), 9.0);
    EXPECT_LE((r.position - last).norm(), 2.0 * 0.05 + 1e-9);  // continuous, never faster than U
    last = r.position;
  }
  // Legs at y = 20, 40, 60, 80 alternating north and south; the first turn is to starboard.
  EXPECT_NEAR(ref.at(10.0).position.y(), 20.0, 1e-12);
  EXPECT_GT(ref.at(10.0).velocity.x(), 0.0);
  const double after_first_turn = (80 + floe::core::kPi * 10) / 2.0 + 5.0;
  EXPECT_NEAR(ref.at(after_first_turn).position.y(), 40.0, 1e-9);
  EXPECT_LT(ref.at(after_first_turn).velocity.x(), 0.0);
  EXPECT_NEAR(ref.at(t_end - 1).position.y(), 80.0, 1e-9);
  // After the last leg (the 4th, southbound) it rests at its end.
  EXPECT_NEAR((ref.at(t_end + 100).position - Vector3d(20, 80, 9)).norm(), 0.0, 1e-9);
  EXPECT_EQ(ref.at(t_end + 100).velocity, Vector3d::Zero());
  expect_velocity_is_derivative(ref, 0.3, t_end - 0.3, 2.9);

  s.along = LawnmowerAxis::east;
  s.legs = 2;
  ScriptedReference east(s);
  EXPECT_NEAR(east.path_length(), 2 * 40.0 + floe::core::kPi * 10.0, 1e-9);
  EXPECT_GT(east.at(1.0).velocity.y(), 0.0);  // first leg east along x = 10
  EXPECT_NEAR(east.at(1.0).position.x(), 10.0, 1e-12);
  EXPECT_NEAR(east.at(east.path_length() / 2 - 1).position.x(), 30.0, 1e-9);  // second leg at x = 30
}

TEST(ScriptedReference, RejectsInconsistentSpecs) {
  ScriptedReferenceSpec s;
  s.speed = -1;
  EXPECT_THROW(ScriptedReference{s}, std::invalid_argument);
  s = ScriptedReferenceSpec{};
  s.kind = ReferenceKind::turn;
  s.radius = 0;
  EXPECT_THROW(ScriptedReference{s}, std::invalid_argument);
  s = ScriptedReferenceSpec{};
  s.kind = ReferenceKind::dive;
  s.depth_max = 10;  // start at 12 m
  EXPECT_THROW(ScriptedReference{s}, std::invalid_argument);
  s = ScriptedReferenceSpec{};
  s.kind = ReferenceKind::lawnmower;
  s.legs = 8;  // 300 m / 50 m + 1 = 7 fit
  EXPECT_THROW(ScriptedReference{s}, std::invalid_argument);
  s.legs = 7;
  EXPECT_NO_THROW(ScriptedReference{s});
}

// advance(): the tangent without rates; the planner's arc with them (a level
// turn at yaw rate r is a circle of radius u / r, a pitch rate turns v̌ in the
// vertical plane), so the controller's reference between two planner
// references stays on the path the planner flies.
TEST(AdvanceReference, TangentWithoutRates) {
  Reference ref;
  ref.position = Eigen::Vector3d(10, 20, 8);
  ref.velocity = Eigen::Vector3d(1.2, -1.6, 0.1);
  const Reference a = floe::control::advance(ref, 0.15);
  EXPECT_EQ(a.position, ref.position + ref.velocity * 0.15);
  EXPECT_EQ(a.velocity, ref.velocity);
}

TEST(AdvanceReference, LevelTurnStaysOnTheCircle) {
  const double u = 2.0, r = deg_to_rad(4.74), psi0 = 0.3;
  Reference ref;
  ref.position = Eigen::Vector3d(50, 60, 10);
  ref.velocity = Eigen::Vector3d(u * std::cos(psi0), u * std::sin(psi0), 0.0);
  ref.yaw_rate = r;
  const double R = u / r;
  // Starboard turn: the centre lies to the right of the heading.
  const Eigen::Vector3d centre = ref.position + R * Eigen::Vector3d(-std::sin(psi0), std::cos(psi0), 0.0);
  for (const double age : {0.05, 0.2, 0.7}) {
    const Reference a = floe::control::advance(ref, age);
    EXPECT_NEAR((a.position - centre).head<2>().norm(), R, 1e-6 * R) << age;
    EXPECT_NEAR(a.position.z(), 10.0, 1e-12);
    EXPECT_NEAR(std::atan2(a.velocity.y(), a.velocity.x()), psi0 + r * age, 1e-9) << age;
    EXPECT_NEAR(a.velocity.norm(), u, 1e-12);
  }
}

TEST(AdvanceReference, PitchRateTurnsTheVelocityDown) {
  Reference ref;
  ref.position = Eigen::Vector3d(0, 0, 10);
  ref.velocity = Eigen::Vector3d(2.0, 0.0, 0.0);
  ref.pitch_rate = -0.1;  // nose down: the path bends toward depth
  const double age = 0.2;
  const Reference a = floe::control::advance(ref, age);
  // theta(t) = q t: z(t) = 10 + (u / q)(cos(q t) - 1) with q < 0, i.e. deeper.
  const double q = ref.pitch_rate;
  EXPECT_NEAR(a.position.z(), 10.0 + 2.0 / q * (std::cos(q * age) - 1.0), 1e-9);
  EXPECT_NEAR(a.position.x(), 2.0 / q * std::sin(q * age), 1e-9);
  EXPECT_NEAR(a.velocity.z(), -2.0 * std::sin(q * age), 1e-9);
}

// With the STP's plan (horizon) the reference follows it past the first step:
// within the first step exactly as without it; past it, step by step with
// each planned input; past the plan's end with its last input held.
TEST(AdvanceReference, FollowsTheStpPlanPastTheFirstStep) {
  const double u = 2.0, r = deg_to_rad(4.0), dt = 0.2, psi0 = 0.5;
  Reference ref;
  ref.position = Eigen::Vector3d(50, 60, 10);
  ref.velocity = Eigen::Vector3d(u * std::cos(psi0), u * std::sin(psi0), 0.0);
  Reference bare = ref;                          // the same reference without its plan
  ref.horizon_dt = dt;
  ref.horizon.assign(5, Eigen::Vector3d(u, 0.0, r));
  ref.horizon[0] = Eigen::Vector3d(u, 0.0, 0.0);  // straight for one step, then a level starboard turn
  EXPECT_DOUBLE_EQ(ref.horizon_span(), 1.0);
  for (const double age : {0.0, 0.1, 0.2}) {
    const Reference a = floe::control::advance(ref, age), b = floe::control::advance(bare, age);
    EXPECT_EQ(a.position, b.position) << age;
    EXPECT_EQ(a.velocity, b.velocity) << age;
    EXPECT_TRUE(a.horizon.empty());
  }
  // Past the first step: on the circle of radius u / r that starts where the
  // straight step ends, heading psi0 + r (age - dt).
  const Eigen::Vector3d turn_start = ref.position + ref.velocity * dt;
  const double R = u / r;
  const Eigen::Vector3d centre = turn_start + R * Eigen::Vector3d(-std::sin(psi0), std::cos(psi0), 0.0);
  for (const double age : {0.35, 0.6, 1.0, 1.7}) {  // 1.7: past the plan's end, its last input held
    const Reference a = floe::control::advance(ref, age);
    EXPECT_NEAR((a.position - centre).head<2>().norm(), R, 1e-6 * R) << age;
    EXPECT_NEAR(std::atan2(a.velocity.y(), a.velocity.x()), psi0 + r * (age - dt), 1e-9) << age;
    EXPECT_NEAR(a.velocity.norm(), u, 1e-12);
    EXPECT_DOUBLE_EQ(a.yaw_rate, r);
  }
  // The planned speed is used step by step.
  ref.horizon[1] = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_NEAR(floe::control::advance(ref, 0.3).velocity.norm(), 1.0, 1e-12);
}
