// Sensor geometry and noise.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/core/angles.hpp"
#include "floe/world/sensors.hpp"

using floe::core::MotionState;
using namespace floe::world;

namespace {

MotionState at(double x, double y, double z) {
  MotionState s;
  s.eta << x, y, z, 0.0, 0.0, 0.0;
  return s;
}

// Draft 17 + 0.1 x - 0.05 y (>= 2 m over the box) on a 4 m grid: linear,
// so the bilinear lookup is exact between the nodes.
IceCanopy sloped_canopy() {
  std::vector<double> v;
  for (int j = 0; j < 76; ++j)
    for (int i = 0; i < 76; ++i) v.push_back(17.0 + 0.1 * (4.0 * i) - 0.05 * (4.0 * j));
  return IceCanopy(0.0, 0.0, 4.0, 4.0, 76, 76, v);
}

}  // namespace

TEST(Dvl, FlatCanopy) {
  const IceCanopy ice = IceCanopy::flat(MissionBox{}, 2.0, 1.5);
  Dvl dvl({}, 1);
  const DvlReading r = dvl.measure(ice, at(123.0, 45.0, 10.0), 3.0);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.t_s, 3.0);
  EXPECT_DOUBLE_EQ(r.altitude_m, 8.5);
  EXPECT_DOUBLE_EQ(r.vehicle_depth_m - r.altitude_m, 1.5);  // t_ice recovered
}

TEST(Dvl, SlopedCanopyIsReadVertically) {
  const IceCanopy ice = sloped_canopy();
  Dvl dvl({}, 1);
  // Pitch and roll do not change the reading: the beam is vertical.
  MotionState s = at(55.5, 30.25, 29.0);
  s.eta[3] = 0.1;
  s.eta[4] = -0.2;
  const double draft = 17.0 + 0.1 * 55.5 - 0.05 * 30.25;
  EXPECT_NEAR(dvl.measure(ice, s, 0.0).altitude_m, 29.0 - draft, 1e-12);
  // Drifting canopy: at t the field is shifted by drift * t.
  IceCanopy drifting = ice;
  drifting.drift = {0.5, 0.0};
  EXPECT_NEAR(dvl.measure(drifting, s, 10.0).altitude_m, 29.0 - (draft - 0.1 * 5.0), 1e-12);
}

TEST(Dvl, NoReturnBeyondMaxRange) {
  const IceCanopy ice = IceCanopy::flat(MissionBox{}, 2.0, 1.0);
  DvlConfig cfg;
  cfg.max_range_m = 8.0;
  Dvl dvl(cfg, 1);
  EXPECT_TRUE(dvl.measure(ice, at(10, 10, 9.0), 0).valid);  // exactly at the range
  const DvlReading far = dvl.measure(ice, at(10, 10, 9.5), 0);
  EXPECT_FALSE(far.valid);
  EXPECT_EQ(far.altitude_m, 0.0);
  // Inside the ice: a (negative) reading, so t_ice = z - a_ice still holds.
  const DvlReading inside = dvl.measure(ice, at(10, 10, 0.25), 0);
  EXPECT_TRUE(inside.valid);
  EXPECT_DOUBLE_EQ(inside.altitude_m, -0.75);
}

TEST(Dvl, NoiseStatistics) {
  const IceCanopy ice = IceCanopy::flat(MissionBox{}, 2.0, 1.0);
  DvlConfig cfg;
  cfg.noise_std_m = 0.2;
  Dvl dvl(cfg, 77);
  const int n = 20000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double e = dvl.measure(ice, at(10, 10, 11.0), i).altitude_m - 10.0;
    s += e;
    s2 += e * e;
  }
  EXPECT_NEAR(s / n, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(s2 / n), 0.2, 0.2 * 0.03);
}

TEST(ChlaSensor, MeasuresAtTheTruePositionWithSeededNoise) {
  const ChlaField field = ChlaField::paper();
  const MotionState s = at(240.0, 230.0, 11.0);
  const double truth = field.value(s.eta.head<3>());
  ChlaSensor a({}, 5), b({}, 5), c({}, 6);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    const ChlaSample x = a.measure(field, s, 5.0 * i);
    const ChlaSample y = b.measure(field, s, 5.0 * i);
    const ChlaSample z = c.measure(field, s, 5.0 * i);
    ASSERT_EQ(x.value, y.value);  // same seed, same readings
    differs = differs || x.value != z.value;
    EXPECT_EQ(x.true_value, truth);
    EXPECT_EQ(x.position, s.eta.head<3>());
    sum += x.value - truth;
    sum2 += (x.value - truth) * (x.value - truth);
  }
  EXPECT_TRUE(differs);
  // sigma = 0.001 mg/m^3: mean within 4 standard errors, std within 3 %
  // (its standard error is sigma / sqrt(2n) = 0.5 %).
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.001 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.001, 0.00003);
}

TEST(ChlaSensor, ClampIsOptional) {
  const ChlaField field = ChlaField::paper();
  ChlaSensorConfig cfg;
  cfg.noise_std = 0.1;  // large against the ~0 field far from the blobs
  ChlaSensor raw(cfg, 3);
  cfg.clamp_nonnegative = true;
  ChlaSensor clamped(cfg, 3);
  int negative = 0;
  for (int i = 0; i < 100; ++i) {
    const double r = raw.measure(field, at(0, 0, 29), i).value;
    const double c = clamped.measure(field, at(0, 0, 29), i).value;
    negative += r < 0;
    EXPECT_EQ(c, std::max(r, 0.0));
  }
  EXPECT_GT(negative, 20);
}

TEST(RidgeDetector, RangeEdges) {
  Ridge r;
  r.center = {100.0, 100.0, 0.0};
  r.semi_axes = {75.0, 7.5, 15.0};
  r.yaw = floe::core::deg_to_rad(90.0);  // long axis east
  RidgeDetectorConfig cfg;
  cfg.all_known = false;
  cfg.range_m = 60.0;
  RidgeDetector det(cfg);
  const std::vector<Ridge> ridges{r};
  // East along the long axis: surface at y = 175, so the range edge is y = 235.
  EXPECT_EQ(det.detect(ridges, at(100.0, 235.0 - 1e-6, 0.0), 0).size(), 1u);
  EXPECT_EQ(det.detect(ridges, at(100.0, 235.0 + 1e-6, 0.0), 0).size(), 0u);
  // North across it: surface at x = 107.5, edge at x = 167.5.
  EXPECT_EQ(det.detect(ridges, at(167.5 - 1e-6, 100.0, 0.0), 0).size(), 1u);
  EXPECT_EQ(det.detect(ridges, at(167.5 + 1e-6, 100.0, 0.0), 0).size(), 0u);
  // Inside: distance 0, detected.
  const auto inside = det.detect(ridges, at(100.0, 100.0, 5.0), 0);
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_EQ(inside[0].distance_m, 0.0);
}

TEST(RidgeDetector, AllKnownAndDrift) {
  std::vector<Ridge> ridges = paper_ridges();
  ridges[1].drift = {0.1, 0.0};
  RidgeDetector det({});  // default: all known
  const auto d = det.detect(ridges, at(290.0, 10.0, 25.0), 100.0);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].index, 0);
  EXPECT_EQ(d[1].index, 1);
  EXPECT_EQ(d[1].ridge.center, Eigen::Vector3d(160.0, 200.0, 0.0));  // centre at t = 100 s
  EXPECT_EQ(d[0].ridge.center, ridges[0].center);
  EXPECT_GT(d[0].distance_m, 60.0);
  EXPECT_NEAR(d[1].ridge.value(ridges[1].center_at(100.0)), 0.0, 1e-15);
}

TEST(NavigationSensor, TruthByDefaultNoisyOnRequest) {
  MotionState truth = at(10, 20, 5);
  truth.eta[5] = 3.1;
  truth.nu << 2.0, 0.1, -0.05, 0.01, 0.02, 0.03;
  NavigationSensor exact({}, 1);
  const MotionState m = exact.measure(truth, 0.0);
  EXPECT_EQ(m.eta, truth.eta);
  EXPECT_EQ(m.nu, truth.nu);

  NavigationConfig cfg;
  cfg.position_noise_std_m = 0.5;
  cfg.attitude_noise_std_rad = 0.1;
  NavigationSensor noisy(cfg, 2);
  const int n = 20000;
  double sx = 0, sx2 = 0;
  bool wrapped = true;
  for (int i = 0; i < n; ++i) {
    const MotionState k = noisy.measure(truth, i * 0.05);
    const double e = k.eta[0] - truth.eta[0];
    sx += e;
    sx2 += e * e;
    wrapped = wrapped && k.eta[5] > -floe::core::kPi && k.eta[5] <= floe::core::kPi;
    EXPECT_EQ(k.nu, truth.nu);  // velocity noise off
  }
  EXPECT_TRUE(wrapped);  // psi = 3.1 + noise crosses pi and is wrapped
  EXPECT_NEAR(sx / n, 0.0, 4 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sx2 / n), 0.5, 0.5 * 0.03);
}
