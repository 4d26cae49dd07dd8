// The safe fallback input sequence: what a planner commands when it has no
// feasible solution of its own left (never an unconstrained reference).
//
// Policy, step by step on the model's own rollout (deterministic):
//   speed  u = u_lo (the slowest admissible surge speed);
//   pitch  level off (theta -> 0), except
//            descend (theta -> theta_lo / 2) while z < z_min + depth_margin
//            (z_min = max(z_lo, t_ice + a_ice,max): away from the ice), or
//            while a ridge lies on the straight look-ahead and passing under
//            it is possible: down to its bottom + 2 depth_margin when that
//            is <= z_hi - depth_margin;
//            climb (theta -> theta_hi / 2) while z > z_hi - depth_margin;
//          q = clamp((theta_target - theta) / dt) within the pitch-rate bounds;
//   yaw    hold the heading (r = 0) while the straight, level look-ahead
//          (lookahead_time at speed u) keeps `clearance_margin` from every
//          ridge and from the x/y bounds; otherwise turn (at up to the
//          yaw-rate bound) toward the smallest heading change in
//          +-30, +-60, ..., 180 deg (right first) whose look-ahead is
//          clear, or, when none is, the one with the largest clearance.
// Clearance of a point p: min over ridges of (sqrt(level(p)) - 1) * min(a, b)
// (about the metric distance outside an ellipsoid) and the distances to
// the x/y bounds (m).
#pragma once

#include "floe/planning/model.hpp"
#include "floe/planning/problem.hpp"

namespace floe::planning {

struct FallbackSettings {
  double depth_margin = 2.0;       // m above z_min / below z_hi that triggers descending / climbing
  double clearance_margin = 5.0;   // m of clearance the straight look-ahead must keep
  double lookahead_time = 20.0;    // s of straight travel checked ahead
};

// Clearance (m, see above) of a position; negative inside a ridge or outside the box.
double clearance(const Eigen::Vector3d& p, const Constraints& constraints);

// `steps` inputs from `state`, `dt` (s) apart.
InputMatrix safe_fallback_inputs(const State& state, const Constraints& constraints, int steps, double dt,
                                 const FallbackSettings& settings = {});

}  // namespace floe::planning
