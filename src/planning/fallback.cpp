#include "floe/planning/fallback.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "floe/core/angles.hpp"

namespace floe::planning {

double clearance(const Eigen::Vector3d& p, const Constraints& constraints) {
  const Bounds& b = constraints.bounds;
  double c = std::min({p.x() - b.x.lo, b.x.hi - p.x(), p.y() - b.y.lo, b.y.hi - p.y()});
  for (const Ridge& ridge : constraints.ridges) {
    const double s = std::sqrt(ridge.level(p)) - 1.0;
    c = std::min(c, s * ridge.semi_axes.minCoeff());
  }
  return c;
}

namespace {

// Smallest clearance along a straight, level run from p on heading psi.
double lookahead_clearance(const Eigen::Vector3d& p, double psi, double distance, const Constraints& constraints) {
  const int samples = 10;
  const Eigen::Vector3d dir(std::cos(psi), std::sin(psi), 0.0);
  double c = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= samples; ++i) c = std::min(c, clearance(p + (distance * i / samples) * dir, constraints));
  return c;
}

// A ridge within `distance` ahead on heading psi (at the current depth).
const Ridge* ridge_ahead(const Eigen::Vector3d& p, double psi, double distance, double margin,
                         const Constraints& constraints) {
  const int samples = 10;
  const Eigen::Vector3d dir(std::cos(psi), std::sin(psi), 0.0);
  for (const Ridge& ridge : constraints.ridges)
    for (int i = 1; i <= samples; ++i) {
      const Eigen::Vector3d q = p + (distance * i / samples) * dir;
      if ((std::sqrt(ridge.level(q)) - 1.0) * ridge.semi_axes.minCoeff() < margin) return &ridge;
    }
  return nullptr;
}

}  // namespace

InputMatrix safe_fallback_inputs(const State& state, const Constraints& constraints, int steps, double dt,
                                 const FallbackSettings& settings) {
  const Bounds& b = constraints.bounds;
  InputMatrix inputs(3, steps);
  State s = state;
  const double u = b.u.lo;
  const double distance = std::max(u, 0.1) * settings.lookahead_time;
  const double z_top = constraints.z_min(), z_bottom = b.z.hi;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d p = s.head<3>();
    const double psi = s[4];

    // Heading.
    double turn = 0.0;
    if (lookahead_clearance(p, psi, distance, constraints) < settings.clearance_margin) {
      double best_clear = -std::numeric_limits<double>::infinity(), best_turn = 0.0;
      bool found = false;
      for (int i = 1; i <= 6 && !found; ++i) {
        for (const double sign : {1.0, -1.0}) {
          if (i == 6 && sign < 0) continue;  // 180 deg once
          const double d = sign * i * floe::core::kPi / 6.0;
          const double c = lookahead_clearance(p, psi + d, distance, constraints);
          if (c >= settings.clearance_margin) {
            best_turn = d;
            found = true;
            break;
          }
          if (c > best_clear) best_clear = c, best_turn = d;
        }
      }
      turn = best_turn;
    }
    const double r = b.r.clamp(turn * std::cos(s[3]) / dt);

    // Pitch.
    double theta_target = 0.0;
    const Ridge* ahead = ridge_ahead(p, psi, distance, settings.clearance_margin, constraints);
    // Pass under a ridge ahead: descend to its bottom + 2 margins when that is above z_hi - margin.
    const double pass_depth = ahead != nullptr ? ahead->center.z() + ahead->semi_axes.z() + 2.0 * settings.depth_margin : 0.0;
    const bool can_pass_under =
        ahead != nullptr && pass_depth <= z_bottom - settings.depth_margin && s[2] < pass_depth;
    if (s[2] < z_top + settings.depth_margin || can_pass_under)
      theta_target = 0.5 * b.theta.lo;
    else if (s[2] > z_bottom - settings.depth_margin)
      theta_target = 0.5 * b.theta.hi;
    theta_target = b.theta.clamp(theta_target);
    const double q = b.q.clamp((theta_target - s[3]) / dt);

    const Input nu(u, q, r);
    inputs.col(k) = nu;
    s = rk4_step(s, nu, dt);
  }
  return inputs;
}

}  // namespace floe::planning
