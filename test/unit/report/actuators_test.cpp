// floe::report::actuator_metrics: sign changes with a deadband, saturation time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "floe/report/actuators.hpp"

namespace floe::report {
namespace {

using floe::core::deg_to_rad;

// Samples every dt from 0 to duration (inclusive) with rudder/stern from f(t).
template <class F>
std::vector<ActuatorSample> series(double duration, double dt, F f) {
  std::vector<ActuatorSample> s;
  const long n = std::lround(duration / dt);
  for (long k = 0; k <= n; ++k) {
    const double t = k * dt;
    ActuatorSample a = f(t);
    a.t = t;
    s.push_back(a);
  }
  return s;
}

TEST(ActuatorMetrics, NoiseInsideTheDeadbandIsNotASignChange) {
  // +-0.01 deg alternating every sample: 1200 crossings of zero, none counted.
  int k = 0;
  const auto s = series(60.0, 0.05, [&](double) {
    const double d = deg_to_rad((k++ % 2 == 0) ? 0.01 : -0.01);
    return ActuatorSample{0.0, d, d, 1200.0};
  });
  const ActuatorMetrics m = actuator_metrics(s);
  EXPECT_EQ(m.rudder.sign_changes, 0);
  EXPECT_EQ(m.stern.sign_changes, 0);
  EXPECT_DOUBLE_EQ(m.duration_s, 60.0);
  // The same with no deadband counts every crossing.
  ActuatorLimits none;
  none.deadband = 0.0;
  EXPECT_EQ(actuator_metrics(s, none).stern.sign_changes, static_cast<int>(s.size()) - 1);
}

TEST(ActuatorMetrics, CountsRealReversalsOncePerMinuteRate) {
  // Stern square wave +-3 deg, period 10 s, sampled 0..120 s: reversals at 5, 10, ..., 120 s = 24.
  const auto s = series(120.0, 0.125, [](double t) {
    const double d = std::fmod(t, 10.0) < 5.0 ? deg_to_rad(3.0) : deg_to_rad(-3.0);
    return ActuatorSample{0.0, 0.0, d, 1000.0};
  });
  const ActuatorMetrics m = actuator_metrics(s);
  EXPECT_EQ(m.stern.sign_changes, 24);
  EXPECT_NEAR(m.stern.sign_changes_per_min, 24 / 2.0, 1e-12);
  EXPECT_EQ(m.rudder.sign_changes, 0);
  EXPECT_NEAR(m.stern.max_abs, deg_to_rad(3.0), 1e-15);
  EXPECT_NEAR(m.stern.rms, deg_to_rad(3.0), 1e-12);
  EXPECT_NEAR(m.rpm_mean, 1000.0, 1e-9);
}

TEST(ActuatorMetrics, AReversalThroughTheBandCountsOnce) {
  const std::vector<ActuatorSample> s{{0.0, deg_to_rad(1.0), 0, 0}, {1.0, 0.0, 0, 0}, {2.0, deg_to_rad(-0.01), 0, 0},
                                      {3.0, deg_to_rad(0.02), 0, 0}, {4.0, deg_to_rad(-1.0), 0, 0},
                                      {5.0, deg_to_rad(-2.0), 0, 0}};
  EXPECT_EQ(actuator_metrics(s).rudder.sign_changes, 1);
}

TEST(ActuatorMetrics, SaturationShareIsTimeWeightedWithTheTolerance) {
  const double lim = deg_to_rad(15.0);
  // 0-10 s at the limit, 10-20 s within 0.5e-3 rad of it (counted), 20-30 s 2e-3 rad inside (not), 30-40 s at 5 deg.
  const auto s = series(40.0, 0.125, [&](double t) {
    const double d = t < 10.0 ? lim : t < 20.0 ? -(lim - 0.5e-3) : t < 30.0 ? lim - 2e-3 : deg_to_rad(5.0);
    return ActuatorSample{0.0, d, 0.0, t < 8.0 ? 1525.0 : 1200.0};
  });
  const ActuatorMetrics m = actuator_metrics(s);
  EXPECT_NEAR(m.rudder.saturated_s, 20.0, 1e-9);
  EXPECT_NEAR(m.rudder.saturated_share, 0.5, 1e-9);
  EXPECT_EQ(m.stern.saturated_share, 0.0);
  EXPECT_NEAR(m.rpm_saturated_share, 8.0 / 40.0, 1e-9);
  // Irregular sampling: each sample holds until the next.
  const std::vector<ActuatorSample> irregular{{0.0, lim, 0, 0}, {3.0, 0.0, 0, 0}, {4.0, lim, 0, 0}, {10.0, 0.0, 0, 0}};
  EXPECT_NEAR(actuator_metrics(irregular).rudder.saturated_share, 0.9, 1e-12);
}

TEST(ActuatorMetrics, ShortOrEmptySeriesHasNoRates) {
  EXPECT_EQ(actuator_metrics({}).samples, 0);
  const ActuatorMetrics one = actuator_metrics({{5.0, 0.2, -0.2, 100.0}});
  EXPECT_EQ(one.duration_s, 0.0);
  EXPECT_EQ(one.stern.sign_changes_per_min, 0.0);
  EXPECT_EQ(one.stern.saturated_share, 0.0);
}

TEST(ActuatorMetrics, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(actuator_metrics({{0.0, 0, 0, 0}, {-1.0, 0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(actuator_metrics({{0.0, nan, 0, 0}}), std::invalid_argument);
  ActuatorLimits bad;
  bad.deadband = -1;
  EXPECT_THROW(actuator_metrics({}, bad), std::invalid_argument);
  bad = ActuatorLimits{};
  bad.stern_max = 0;
  EXPECT_THROW(actuator_metrics({}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace floe::report
