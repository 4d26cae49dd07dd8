// Ridge ellipsoids and the Chla field.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "floe/core/angles.hpp"
#include "floe/world/chla.hpp"
#include "floe/world/ridge.hpp"

using floe::core::deg_to_rad;
using floe::world::ChlaField;
using floe::world::MissionBox;
using floe::world::Ridge;

namespace {

Ridge yawed_ridge() {
  Ridge r;
  r.center = {100.0, 150.0, 2.0};
  r.semi_axes = {75.0, 7.5, 15.0};
  r.yaw = deg_to_rad(30.0);
  return r;
}

// A point on the surface at ellipsoidal angles (lon, lat), in NED.
Eigen::Vector3d surface_point(const Ridge& r, double lon, double lat) {
  const Eigen::Vector3d local(r.semi_axes.x() * std::cos(lat) * std::cos(lon),
                              r.semi_axes.y() * std::cos(lat) * std::sin(lon), r.semi_axes.z() * std::sin(lat));
  return r.center + r.rotation() * local;
}

}  // namespace

TEST(Ridge, ZeroAtCentreOneOnTheSurface) {
  const Ridge r = yawed_ridge();
  EXPECT_DOUBLE_EQ(r.value(r.center), 0.0);
  for (double lon = 0; lon < 6.3; lon += 0.7)
    for (double lat = -1.5; lat < 1.6; lat += 0.5) EXPECT_NEAR(r.value(surface_point(r, lon, lat)), 1.0, 1e-12);
  // The long axis points at the yaw: 75 m along bearing 30 deg is on the surface,
  // 75 m along bearing 120 deg is far outside.
  const Eigen::Vector3d along(std::cos(r.yaw), std::sin(r.yaw), 0.0);
  const Eigen::Vector3d across(-std::sin(r.yaw), std::cos(r.yaw), 0.0);
  EXPECT_NEAR(r.value(r.center + 75.0 * along), 1.0, 1e-12);
  EXPECT_NEAR(r.value(r.center + 7.5 * across), 1.0, 1e-12);
  EXPECT_NEAR(r.value(r.center + 75.0 * across), 100.0, 1e-9);
}

TEST(Ridge, ValueIsTheShapeMatrixQuadraticForm) {
  const Ridge r = yawed_ridge();
  const Eigen::Matrix3d p = r.shape_matrix();
  EXPECT_NEAR((p - p.transpose()).norm(), 0.0, 1e-16);
  const Eigen::Vector3d q(130.0, 170.0, 9.0);
  EXPECT_NEAR(r.value(q), (q - r.center).dot(p * (q - r.center)), 1e-12);
  Ridge paper = floe::world::paper_ridges()[0];
  const Eigen::Matrix3d expected = Eigen::Vector3d(1 / 75.0 / 75.0, 1 / 7.5 / 7.5, 1 / 15.0 / 15.0).asDiagonal();
  EXPECT_NEAR((paper.shape_matrix() - expected).norm(), 0.0, 1e-18);
}

TEST(Ridge, DriftMovesIt) {
  Ridge r = yawed_ridge();
  r.drift = {0.3, -0.1};
  const double t = 50.0;
  const Eigen::Vector3d moved = r.center + Eigen::Vector3d(15.0, -5.0, 0.0);
  EXPECT_NEAR(r.value(moved, t), 0.0, 1e-15);
  EXPECT_GT(r.value(r.center, t), 0.0);
  const Eigen::Vector3d q(120.0, 160.0, 5.0);
  EXPECT_NEAR(r.value(q + Eigen::Vector3d(15.0, -5.0, 0.0), t), r.value(q, 0.0), 1e-12);
}

TEST(Ridge, GradientMatchesCentralDifferences) {
  Ridge r = yawed_ridge();
  r.drift = {0.2, 0.1};
  const Eigen::Vector3d q(120.0, 160.0, 5.0);
  const Eigen::Vector3d g = r.gradient(q, 7.0);
  const double h = 1e-4;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = h;
    const double fd = (r.value(q + e, 7.0) - r.value(q - e, 7.0)) / (2 * h);
    EXPECT_NEAR(g[i], fd, 1e-8 * std::max(1.0, std::abs(fd)));
  }
}

TEST(Ridge, DistanceToTheSurface) {
  const Ridge r = yawed_ridge();
  const Eigen::Vector3d along(std::cos(r.yaw), std::sin(r.yaw), 0.0);
  EXPECT_NEAR(r.distance(r.center + 100.0 * along), 25.0, 1e-9);
  EXPECT_NEAR(r.distance(r.center + Eigen::Vector3d(0, 0, 40.0)), 25.0, 1e-9);
  EXPECT_EQ(r.distance(r.center), 0.0);
  EXPECT_EQ(r.distance(r.center + 70.0 * along), 0.0);
  // A generic point: the closest point is on the surface, p - q is along the
  // surface normal (the gradient), and no sampled surface point is closer.
  const Eigen::Vector3d p(150.0, 120.0, 18.0);
  const Eigen::Vector3d q = r.closest_point(p);
  EXPECT_NEAR(r.value(q), 1.0, 1e-12);
  const Eigen::Vector3d n = r.gradient(q).normalized();
  EXPECT_NEAR((p - q).normalized().cross(n).norm(), 0.0, 1e-9);
  EXPECT_GT((p - q).dot(n), 0.0);
  const double d = r.distance(p);
  double sampled = HUGE_VAL;
  for (double lon = 0; lon < 2 * floe::core::kPi; lon += 0.002)
    for (double lat = -floe::core::kPi / 2; lat <= floe::core::kPi / 2; lat += 0.01)
      sampled = std::min(sampled, (p - surface_point(r, lon, lat)).norm());
  EXPECT_LE(d, sampled + 1e-9);
  EXPECT_GT(d, sampled - 0.05);
}

TEST(Chla, PaperFieldValues) {
  const ChlaField f = ChlaField::paper();
  ASSERT_EQ(f.blobs().size(), 3u);
  // At a centre: its own blob (1) plus the others' tails.
  const Eigen::Vector3d c3(250, 250, 10);
  const double expected = 1.0 + std::exp(-(100.0 * 100.0) / (75.0 * 75.0) - 1.0 / 4.0) +
                          std::exp(-(100.0 * 100.0) / (75.0 * 75.0) - 4.0 / 16.0);
  EXPECT_NEAR(f.value(c3), expected, 1e-12);
  EXPECT_LT(f.value({0, 0, 30}), 1e-3);
}

TEST(Chla, GradientMatchesCentralDifferences) {
  const ChlaField f = ChlaField::paper();
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(200, 180, 9), Eigen::Vector3d(60, 260, 3), Eigen::Vector3d(251, 149, 12.5)}) {
    const Eigen::Vector3d g = f.gradient(q);
    const double h = 1e-4;  // truncation ~ f''' h^2 / 6 ~ 1e-10 with the 4 m lengthscale
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[i] = h;
      EXPECT_NEAR(g[i], (f.value(q + e) - f.value(q - e)) / (2 * h), 1e-9);
    }
  }
}

TEST(Chla, MaximumIsAbout1_34NearTheThirdCentre) {
  // case-study.md: the field peaks at 1.34 mg/m^3 at about [234, 234, 10].
  const ChlaField f = ChlaField::paper();
  const auto m = floe::world::locate_maximum(f, MissionBox{}, 2.0);
  std::printf("Chla maximum %.6f mg/m^3 at [%.3f, %.3f, %.3f]\n", m.value, m.position.x(), m.position.y(),
              m.position.z());
  EXPECT_NEAR(m.value, 1.34, 0.005);
  EXPECT_NEAR(m.position.x(), 234.0, 1.0);
  EXPECT_NEAR(m.position.y(), 234.0, 1.0);
  EXPECT_NEAR(m.position.z(), 10.0, 0.2);
  EXPECT_LT(f.gradient(m.position).norm(), 1e-6);
  // No point of a 0.5 m grid around it is higher.
  for (double dx = -5; dx <= 5; dx += 0.5)
    for (double dy = -5; dy <= 5; dy += 0.5)
      for (double dz = -2; dz <= 2; dz += 0.5) EXPECT_LE(f.value(m.position + Eigen::Vector3d(dx, dy, dz)), m.value);
}

TEST(Chla, AboutOnePointEightPercentOfTheBoxIsAboveOne) {
  const double frac = floe::world::fraction_above(ChlaField::paper(), MissionBox{}, 1.0, 1.0);
  std::printf("fraction of the box with Chla >= 1.0 mg/m^3 (1 m cells): %.5f\n", frac);
  EXPECT_NEAR(frac, 0.018, 0.001);
  EXPECT_EQ(floe::world::fraction_above(ChlaField::paper(), MissionBox{}, 1.4, 2.0), 0.0);
  EXPECT_EQ(floe::world::fraction_above(ChlaField::paper(), MissionBox{}, -1.0, 5.0), 1.0);
}
