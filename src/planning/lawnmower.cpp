#include "floe/planning/lawnmower.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "floe/core/angles.hpp"
#include "floe/planning/fallback.hpp"
#include "floe/planning/model.hpp"

namespace floe::planning {

std::vector<Eigen::Vector3d> lawnmower_waypoints(const LawnmowerSpec& s) {
  std::vector<Eigen::Vector3d> out;
  const int across = s.along_north ? 1 : 0;  // the axis the legs are spaced along
  const int along = 1 - across;
  const double lo = s.box_min[across], hi = s.box_max[across];
  const int legs = static_cast<int>(std::floor((hi - lo) / s.spacing)) + 1;
  bool forward = true;
  for (const double z : s.depths) {
    for (int i = 0; i < legs; ++i) {
      const double c = lo + i * s.spacing;
      Eigen::Vector2d a, b;
      a[across] = b[across] = c;
      a[along] = forward ? s.box_min[along] : s.box_max[along];
      b[along] = forward ? s.box_max[along] : s.box_min[along];
      out.emplace_back(a.x(), a.y(), z);
      out.emplace_back(b.x(), b.y(), z);
      forward = !forward;
    }
  }
  return out;
}

LawnmowerPlanner::LawnmowerPlanner(LawnmowerSpec spec) : spec_(std::move(spec)) {
  if (!(spec_.spacing > 0) || spec_.depths.empty() || !(spec_.box_min.array() < spec_.box_max.array()).all() ||
      !(spec_.capture_radius > 0))
    throw std::invalid_argument("lawnmower: spacing > 0, at least one depth, box_min < box_max, capture_radius > 0");
  waypoints_ = lawnmower_waypoints(spec_);
}

namespace {

bool reached(const State& eta, const Eigen::Vector3d& wp, double radius) {
  return std::hypot(eta[0] - wp.x(), eta[1] - wp.y()) < radius;
}

// The smallest clearance (fallback.hpp: to the x, y bounds and the ridges)
// on a level run of `distance` from eta's position on heading psi.
double run_clearance(const State& eta, double psi, double distance, const Constraints& c) {
  double out = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d q(eta[0] + distance * i / 4 * std::cos(psi), eta[1] + distance * i / 4 * std::sin(psi), eta[2]);
    out = std::min(out, clearance(q, c));
  }
  return out;
}

Input pursue(const State& eta, const Eigen::Vector3d& wp, const Constraints& c, const LawnmowerSpec& s) {
  const double dx = wp.x() - eta[0], dy = wp.y() - eta[1];
  const double heading_error = floe::core::wrap_pi(std::atan2(dy, dx) - eta[4]);
  const double dxy = std::max(std::hypot(dx, dy), 10.0);
  const double theta_d = c.bounds.theta.clamp(-std::atan2(wp.z() - eta[2], dxy));
  Input nu;
  nu[0] = c.bounds.u.lo;
  nu[1] = c.bounds.q.clamp(s.pitch_gain * (theta_d - eta[3]));
  nu[2] = c.bounds.r.clamp(s.yaw_gain * heading_error);
  // Avoidance: when the run ahead (twice the tightest turn's radius) on the
  // heading this input turns to reaches a ridge margin or a position bound,
  // turn at the full rate toward the side with more clearance 45 deg off.
  const double r_max = std::min(-c.bounds.r.lo, c.bounds.r.hi);
  if (r_max > 0) {
    const double look = 2.0 * nu[0] / r_max;
    const double psi_next = eta[4] + nu[2] * 2.0;  // the heading the pursuit turns to in 2 s
    if (run_clearance(eta, psi_next, look, c) < 0.0) {
      const double left = run_clearance(eta, eta[4] - M_PI / 4, look, c);
      const double right = run_clearance(eta, eta[4] + M_PI / 4, look, c);
      nu[2] = right >= left ? c.bounds.r.hi : c.bounds.r.lo;
    }
  }
  return nu;
}

}  // namespace

double escape_turn_radius(const Constraints& c) {
  const double r_max = std::min(-c.bounds.r.lo, c.bounds.r.hi);
  return r_max > 0 ? c.bounds.u.lo / r_max : std::numeric_limits<double>::infinity();
}

double escape_circle_clearance(const State& eta, double side, const Constraints& c) {
  const double radius = escape_turn_radius(c);
  if (!std::isfinite(radius)) return -std::numeric_limits<double>::infinity();
  const double psi = eta[4];
  const double cx = eta[0] - side * radius * std::sin(psi), cy = eta[1] + side * radius * std::cos(psi);
  // 10 deg apart: chords of 0.17 R (2.3 m at the paper's 13.3 m), well inside a ridge margin.
  const int samples = 36;
  double out = std::numeric_limits<double>::infinity();
  for (int i = 0; i < samples; ++i) {
    const double a = 2.0 * M_PI * i / samples;
    out = std::min(out, clearance(Eigen::Vector3d(cx + radius * std::cos(a), cy + radius * std::sin(a), eta[2]), c));
  }
  return out;
}

bool escape_circle_clear(const State& eta, double side, const Constraints& c) {
  return escape_circle_clearance(eta, side, c) >= 0.0;
}

bool has_escape(const State& eta, const Constraints& c) {
  return escape_circle_clear(eta, 1.0, c) || escape_circle_clear(eta, -1.0, c);
}

namespace {

// The pursuit input, unless the state it leads to keeps no escape circle
// with `margin` of clearance: then the tightest turn (u, q as pursued, r at
// its bound) toward the side whose circle from eta has more clearance, which
// keeps eta on that circle. The margin covers the STP smoothing a step in r
// (its input-rate weight), which moves the planner state off the plan's
// circle by a few metres. Neither circle clear (a start without one): the
// pursuit input as it is.
Input viable_input(const State& eta, const Input& pursued, double dt, const Constraints& c, double margin) {
  const State next = rk4_step(eta, pursued, dt);
  if (std::max(escape_circle_clearance(next, 1.0, c), escape_circle_clearance(next, -1.0, c)) >= margin) return pursued;
  const double right = escape_circle_clearance(eta, 1.0, c), left = escape_circle_clearance(eta, -1.0, c);
  if (std::max(right, left) < 0.0) return pursued;
  Input turn = pursued;
  turn[2] = right >= left ? c.bounds.r.hi : c.bounds.r.lo;
  return turn;
}

// A waypoint the planners cannot reach: outside the x, y bounds or inside a ridge margin.
bool blocked(const Eigen::Vector3d& wp, const Constraints& c) { return clearance(wp, c) < 0.0; }

}  // namespace

Plan LawnmowerPlanner::plan(const State& eta0, double t0, const Constraints& constraints, const Horizon& horizon) {
  // Reached waypoints, and those inside a ridge margin or past the bounds
  // (never reached), advance the survey; at most one lap per call.
  for (std::size_t skipped = 0; skipped < waypoints_.size() &&
                                (reached(eta0, waypoints_[index_], spec_.capture_radius) ||
                                 blocked(waypoints_[index_], constraints));
       ++skipped) {
    advance();
  }
  // A waypoint the vehicle has come no closer to for a whole tightest
  // circle (2 pi R / u: the escape rule kept turning it away) is not reached
  // from here: the survey gives it up and moves on.
  const double distance = std::hypot(eta0[0] - waypoints_[index_].x(), eta0[1] - waypoints_[index_].y());
  if (!spec_.escape) {
    // no giving up without the escape rule
  } else if (!closest_ || closest_->index != index_ || distance < closest_->distance) {
    closest_ = Closest{index_, distance, t0};
  } else if (t0 - closest_->t >= 2.0 * M_PI * escape_turn_radius(constraints) / std::max(constraints.bounds.u.lo, 0.1)) {
    advance();
    ++unreachable_;
    closest_.reset();
  }
  Plan p;
  p.t0 = t0;
  p.dt = horizon.dt;
  p.initial_state = eta0;
  p.inputs.resize(3, horizon.steps);
  p.states.resize(5, horizon.steps);
  State eta = eta0;
  std::size_t k_index = index_;
  for (int k = 0; k < horizon.steps; ++k) {
    for (std::size_t skipped = 0; skipped < waypoints_.size() &&
                                  (reached(eta, waypoints_[k_index], spec_.capture_radius) ||
                                   blocked(waypoints_[k_index], constraints));
         ++skipped)
      k_index = (k_index + 1) % waypoints_.size();
    const Input pursued = pursue(eta, waypoints_[k_index], constraints, spec_);
    const Input nu = spec_.escape ? viable_input(eta, pursued, horizon.dt, constraints, spec_.escape_margin) : pursued;
    eta = rk4_step(eta, nu, horizon.dt);
    p.inputs.col(k) = nu;
    p.states.col(k) = eta;
  }
  return p;
}

void LawnmowerPlanner::advance() {
  if (++index_ == waypoints_.size()) {
    index_ = 0;
    ++laps_;
  }
}

}  // namespace floe::planning
