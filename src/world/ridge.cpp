#include "floe/world/ridge.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace floe::world {

Eigen::Vector3d Ridge::center_at(double t_s) const {
  return center + Eigen::Vector3d(drift.x() * t_s, drift.y() * t_s, 0.0);
}

Eigen::Matrix3d Ridge::rotation() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d Ridge::shape_matrix() const {
  const Eigen::Matrix3d r = rotation();
  const Eigen::Vector3d inv2 = semi_axes.cwiseProduct(semi_axes).cwiseInverse();
  return r * inv2.asDiagonal() * r.transpose();
}

double Ridge::value(const Eigen::Vector3d& p, double t_s) const {
  // In the ridge frame the quadratic form is a sum of squares: cheaper and
  // exactly symmetric, same value as (p-c)^T P (p-c).
  const Eigen::Vector3d q = rotation().transpose() * (p - center_at(t_s));
  return q.cwiseQuotient(semi_axes).squaredNorm();
}

Eigen::Vector3d Ridge::gradient(const Eigen::Vector3d& p, double t_s) const {
  return 2.0 * shape_matrix() * (p - center_at(t_s));
}

Eigen::Vector3d Ridge::closest_point(const Eigen::Vector3d& p, double t_s) const {
  const Eigen::Matrix3d r = rotation();
  const Eigen::Vector3d c = center_at(t_s);
  const Eigen::Vector3d q = r.transpose() * (p - c);
  const Eigen::Vector3d e2 = semi_axes.cwiseProduct(semi_axes);
  if (q.cwiseQuotient(semi_axes).squaredNorm() <= 1.0) return p;
  const auto f = [&](double s) {
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      const double t = semi_axes[i] * q[i] / (s + e2[i]);
      sum += t * t;
    }
    return sum - 1.0;
  };
  double lo = 0.0, hi = semi_axes.cwiseProduct(q).norm();
  // Bisect until the bracket stops shrinking (at most ~1100 halvings of a double).
  for (int it = 0; it < 2000; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (f(mid) > 0 ? lo : hi) = mid;
  }
  const double s = 0.5 * (lo + hi);
  Eigen::Vector3d x;
  for (int i = 0; i < 3; ++i) x[i] = e2[i] * q[i] / (s + e2[i]);
  return c + r * x;
}

double Ridge::distance(const Eigen::Vector3d& p, double t_s) const {
  if (value(p, t_s) <= 1.0) return 0.0;
  return (p - closest_point(p, t_s)).norm();
}

std::vector<Ridge> paper_ridges() {
  Ridge a;
  a.center = {100.0, 100.0, 0.0};
  a.semi_axes = {75.0, 7.5, 15.0};
  Ridge b = a;
  b.center = {150.0, 200.0, 0.0};
  return {a, b};
}

}  // namespace floe::world
