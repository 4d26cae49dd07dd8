// Ice ridges as ellipsoids (paper Sections 4.2, 4.3).
//
// NED metres. A ridge has centre c (at t = 0), semi-axes (a, b, c) along its
// own axes, and a yaw psi_o about NED z (positive from north towards east):
//   R = [cos psi_o, -sin psi_o, 0; sin psi_o, cos psi_o, 0; 0, 0, 1]
//   P = R diag(1/a^2, 1/b^2, 1/c^2) R^T                  (shape matrix)
//   value(p, t) = (p - c(t))^T P (p - c(t)),  c(t) = c + [drift_x t, drift_y t, 0]
// value < 1 inside, = 1 on the surface, > 1 outside; the planners' collision
// constraint is value >= 1. The paper's ridges: centres [100, 100, 0] and
// [150, 200, 0], semi-axes [75, 7.5, 15] m, yaw 0 (half of each ellipsoid is
// above the sea surface z = 0, which is harmless).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace floe::world {

struct Ridge {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();     // c at t = 0 (m), NED
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();  // (a, b, c) along the ridge's x, y, z (m), > 0
  double yaw = 0.0;                                     // psi_o (rad), about NED z
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();      // centre velocity (m/s), NED x, y

  Eigen::Vector3d center_at(double t_s) const;
  Eigen::Matrix3d rotation() const;      // R (ridge axes -> NED)
  Eigen::Matrix3d shape_matrix() const;  // P, symmetric positive definite
  double value(const Eigen::Vector3d& p, double t_s = 0.0) const;
  // d value / d p = 2 P (p - c(t)).
  Eigen::Vector3d gradient(const Eigen::Vector3d& p, double t_s = 0.0) const;
  // Euclidean distance (m) from p to the ellipsoid's surface when p is
  // outside (value > 1); 0 when p is inside or on it. Exact up to rounding:
  // in the ridge frame, q = R^T (p - c), the closest surface point is
  // x_i = e_i^2 q_i / (s + e_i^2) with s > 0 the root of
  //   F(s) = sum_i (e_i q_i / (s + e_i^2))^2 - 1,
  // F decreasing on s >= 0, F(0) = value - 1 > 0 and F(|e o q|) <= 0, found by
  // bisection to machine precision (Eberly, "Distance from a point to an
  // ellipse, an ellipsoid, or a hyperellipsoid", 2013).
  double distance(const Eigen::Vector3d& p, double t_s = 0.0) const;
  // The closest surface point for an outside p (p itself when inside).
  Eigen::Vector3d closest_point(const Eigen::Vector3d& p, double t_s = 0.0) const;
};

// The paper's two ridges (Section 4.3).
std::vector<Ridge> paper_ridges();

}  // namespace floe::world
