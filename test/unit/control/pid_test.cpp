#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "floe/control/pid.hpp"
#include "floe/core/angles.hpp"

using floe::control::ErrorWrap;
using floe::control::Pid;
using floe::control::PidGains;
using floe::core::deg_to_rad;

namespace {

// First-order plant τ ẏ = −y + u, integrated exactly over a ZOH step of dt.
struct FirstOrder {
  double tau = 1.0, y = 0.0;
  double step(double u, double dt) {
    const double a = std::exp(-dt / tau);
    y = a * y + (1 - a) * u;
    return y;
  }
};

}  // namespace

TEST(Pid, TermsAreTheDocumentedFormula) {
  PidGains g;
  g.kp = 2.0;
  g.ki = 0.5;
  g.kd = 0.3;
  Pid pid(g);
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, 0.1, 0.25), 0.25 + 2.0 + 0.05);
  EXPECT_DOUBLE_EQ(pid.terms().integral, 0.05);
  // Measured rate 4 (the measurement rising toward the setpoint): −k_d·4.
  EXPECT_DOUBLE_EQ(pid.update(0.5, 4.0, 0.1), 2.0 * 0.5 + (0.05 + 0.025) - 0.3 * 4.0);
  pid.reset(0.2);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.2);
}

TEST(Pid, StepResponseOfAFirstOrderPlant) {
  // τ = 1 s plant; PI + D-on-measurement. Closed loop (continuous, D ignored):
  // s² + (1 + k_p)s + k_i with k_p = 3, k_i = 4: ω = 2 rad/s, ζ = 1.
  PidGains g;
  g.kp = 3.0;
  g.ki = 4.0;
  g.kd = 0.2;
  g.output_min = -10;
  g.output_max = 10;
  Pid pid(g);
  FirstOrder plant;
  const double dt = 0.01, setpoint = 1.0;
  double peak = 0, t10 = -1, t90 = -1, rate = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * dt;
    const double before = plant.y;
    const double u = pid.update(setpoint - plant.y, rate, dt);
    plant.step(u, dt);
    rate = (plant.y - before) / dt;
    peak = std::max(peak, plant.y);
    if (t10 < 0 && plant.y >= 0.1) t10 = t;
    if (t90 < 0 && plant.y >= 0.9) t90 = t;
  }
  EXPECT_NEAR(plant.y, setpoint, 1e-6);  // integral action: no steady error
  EXPECT_LT(peak, 1.15);                 // the PI zero gives a little overshoot
  EXPECT_GT(peak, 1.0);
  EXPECT_GT(t90 - t10, 0.3);
  EXPECT_LT(t90 - t10, 1.5);
  // Without the integral the steady error is 1/(1 + k_p) = 25 %.
  g.ki = 0.0;
  Pid p_only(g);
  FirstOrder plant2;
  for (int k = 0; k < 2000; ++k) plant2.step(p_only.update(setpoint - plant2.y, 0.0, dt), dt);
  EXPECT_NEAR(plant2.y, 0.75, 1e-6);
}

TEST(Pid, SaturatedOutputDoesNotWindUp) {
  PidGains g;
  g.kp = 1.0;
  g.ki = 2.0;
  g.output_min = -1.0;
  g.output_max = 1.0;
  Pid pid(g);
  FirstOrder plant;
  const double dt = 0.05;
  // 60 s at an unreachable setpoint (2 with |u| ≤ 1): an unguarded integral
  // would reach k_i·1·60 = 120.
  for (int k = 0; k < 1200; ++k) plant.step(pid.update(2.0 - plant.y, 0.0, dt), dt);
  EXPECT_NEAR(plant.y, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(pid.terms().output, 1.0);
  EXPECT_TRUE(pid.saturated());
  EXPECT_LE(pid.integral(), 1.0 + 1e-12);  // stopped once the output hit the limit
  // Setpoint back to 0: the output leaves the limit at once and y settles.
  double recovery = -1;
  for (int k = 0; k < 400; ++k) {
    const double u = pid.update(0.0 - plant.y, 0.0, dt);
    if (k == 0) {
      EXPECT_LT(u, 1.0);
    }
    plant.step(u, dt);
    if (recovery < 0 && std::abs(plant.y) < 0.05) recovery = (k + 1) * dt;
  }
  EXPECT_GT(recovery, 0.0);
  EXPECT_LT(recovery, 4.0);  // bounded by the loop, not by 60 s of windup
  EXPECT_NEAR(plant.y, 0.0, 1e-3);
}

TEST(Pid, IntegralLimitClamps) {
  PidGains g;
  g.ki = 1.0;
  g.integral_limit = 0.3;
  Pid pid(g);
  for (int k = 0; k < 100; ++k) pid.update(1.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.3);
  for (int k = 0; k < 100; ++k) pid.update(-1.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(pid.integral(), -0.3);
}

TEST(Pid, SetpointStepGivesNoDerivativeKick) {
  PidGains g;
  g.kp = 1.0;
  g.kd = 5.0;
  Pid pid(g);
  const double dt = 0.05;
  EXPECT_DOUBLE_EQ(pid.update_from_measurement(0.0, 2.0, dt), -2.0);
  // Setpoint jumps by 10 while the measurement stays: only k_p·Δe appears;
  // derivative on the error would add k_d·10/dt = 1000.
  EXPECT_DOUBLE_EQ(pid.update_from_measurement(10.0, 2.0, dt), 8.0);
  EXPECT_DOUBLE_EQ(pid.terms().derivative, 0.0);
  // The measurement moving does produce damping: rate (2.1 − 2)/0.05 = 2.
  pid.update_from_measurement(10.0, 2.1, dt);
  EXPECT_NEAR(pid.terms().derivative, -5.0 * 2.0, 1e-9);
}

TEST(Pid, AngleErrorWrapsAcrossPi) {
  PidGains g;
  g.kp = 1.0;
  g.kd = 1.0;
  Pid pid(g, ErrorWrap::angle);
  // 350° of error is −10°.
  EXPECT_NEAR(pid.update(deg_to_rad(350.0), 0.0, 0.1), deg_to_rad(-10.0), 1e-12);
  // Setpoint 179°, measurement −179° (= 181°): error −2°, not +358°.
  pid.reset();
  EXPECT_NEAR(pid.update_from_measurement(deg_to_rad(179.0), deg_to_rad(-179.0), 0.1), deg_to_rad(-2.0), 1e-12);
  // The measurement crosses ±π from −179° to +179° (−2° in 0.1 s): rate −20°/s.
  pid.update_from_measurement(deg_to_rad(179.0), deg_to_rad(179.0), 0.1);
  EXPECT_NEAR(pid.terms().derivative, -deg_to_rad(-20.0), 1e-12);
  EXPECT_NEAR(pid.terms().proportional, 0.0, 1e-12);
  // A linear loop does not wrap.
  Pid linear(g);
  EXPECT_NEAR(linear.update(deg_to_rad(350.0), 0.0, 0.1), deg_to_rad(350.0), 1e-12);
}

TEST(Pid, DerivativeFilterIsFirstOrder) {
  PidGains g;
  g.kd = 1.0;
  g.derivative_filter_tau = 0.45;
  Pid pid(g);
  const double dt = 0.05;
  pid.update(0.0, 0.0, dt);  // starts the filter at 0
  double expected = 0.0;
  for (int k = 0; k < 30; ++k) {
    expected += dt / (0.45 + dt) * (1.0 - expected);
    EXPECT_NEAR(pid.update(0.0, 1.0, dt), -expected, 1e-14);
  }
  EXPECT_GT(expected, 0.9);  // ≈ 1 − 0.9^30
  // A repeated tick (dt = 0) changes nothing.
  const double before = pid.integral();
  EXPECT_NEAR(pid.update(1.0, 1.0, 0.0), -expected, 1e-14);
  EXPECT_DOUBLE_EQ(pid.integral(), before);
}

TEST(Pid, RejectsInvalidGains) {
  PidGains g;
  g.kp = -1;
  EXPECT_THROW(Pid{g}, std::invalid_argument);
  g = PidGains{};
  g.output_min = 1;
  g.output_max = -1;
  EXPECT_THROW(Pid{g}, std::invalid_argument);
  g = PidGains{};
  g.derivative_filter_tau = -0.1;
  EXPECT_THROW(Pid{g}, std::invalid_argument);
}
