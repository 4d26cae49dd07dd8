// The lawnmower baseline: a pre-programmed survey of parallel legs, turned
// into plans of the planner model so that it runs through the same STP (and
// so under the same safety constraints) as the adaptive LTP.
//
// Waypoints: for each depth in turn, legs `spacing` apart across the area,
// alternating direction (boustrophedon), along north (x) or east (y); the
// survey repeats when it ends. A plan is a pure-pursuit rollout of the
// planner model from eta_0: at each step the yaw rate turns toward the
// current waypoint, r = sat(k_r wrap(psi_wp - psi)), and the pitch rate
// steers to the pitch that reaches the waypoint's depth,
//   theta_d = sat(-atan2(z_wp - z, max(d_xy, 10 m))),  q = sat(k_q (theta_d - theta)),
// within the input and pitch bounds; a waypoint is reached within
// capture_radius (horizontal). Speed: the lowest allowed u.
// Avoidance (the STP's 2 s horizon is too short to turn away from a ridge
// margin or a bound met head-on): when the level run ahead, twice the
// tightest turn's radius (u / r_max) on the heading the pursuit turns to,
// loses clearance (fallback.hpp: a ridge margin or an x, y bound), the yaw
// rate is the full r toward the side whose 45 deg run has more clearance.
// Waypoints inside a ridge margin or past the bounds are skipped.
// Escape, when `escape` is set (a wedge between two ridge margins, or a
// margin and a bound, is a trap no 2 s STP turns out of): each step's input is the pursuit's only
// when the state it leads to keeps an escape circle (below) with
// escape_margin of clearance; otherwise the tightest turn onto the current
// state's circle with more clearance. A waypoint eta_0 has come no closer
// to for a whole tightest circle (2 pi R / u) is given up (unreachable()).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "floe/planning/planners.hpp"
#include "floe/planning/problem.hpp"

namespace floe::planning {

struct LawnmowerSpec {
  Eigen::Vector2d box_min{30.0, 30.0};  // m, NED x, y
  Eigen::Vector2d box_max{270.0, 270.0};
  double spacing = 40.0;                // m between legs, > 0
  std::vector<double> depths{10.0};     // m
  bool along_north = true;              // legs along x
  double capture_radius = 8.0;          // m
  double yaw_gain = 0.5;                // k_r (1/s)
  double pitch_gain = 0.5;              // k_q (1/s)
  // The escape rule (below) and giving up a waypoint not approached for a
  // circle. Off by default: its turns at the full rate near a face need a
  // box margin that covers the vehicle running wide (planner.box_margin
  // auto); with 1 m the vehicle left the box by 3.2 m.
  bool escape = false;
  double escape_margin = 5.0;           // m of clearance a step's escape circle keeps (escape rule)
};

// The survey's waypoints in order (x, y, z).
std::vector<Eigen::Vector3d> lawnmower_waypoints(const LawnmowerSpec& spec);

class LawnmowerPlanner {
 public:
  explicit LawnmowerPlanner(LawnmowerSpec spec);  // std::invalid_argument on a bad spec
  // The plan from eta_0 at t0; advances the current waypoint when eta_0 has reached it.
  Plan plan(const State& eta0, double t0, const Constraints& constraints, const Horizon& horizon);
  std::size_t current_waypoint() const { return index_; }
  std::size_t laps() const { return laps_; }  // completed surveys
  // Waypoints given up: no closer for a whole tightest circle (the escape rule turned away).
  std::size_t unreachable() const { return unreachable_; }
  const std::vector<Eigen::Vector3d>& waypoints() const { return waypoints_; }

 private:
  void advance();  // to the next waypoint (a lap when it wraps)

  LawnmowerSpec spec_;
  std::vector<Eigen::Vector3d> waypoints_;
  std::size_t index_ = 0;
  std::size_t laps_ = 0;
  std::size_t unreachable_ = 0;
  struct Closest {
    std::size_t index;  // the waypoint
    double distance;    // m, the closest eta0 came to it (horizontally)
    double t;           // s, when
  };
  std::optional<Closest> closest_;
};

// The escape rule. The planner model's tightest level turn (radius
// R = u_lo / r_max, u_lo and r_max = min(-r_lo, r_hi) of the bounds) from
// eta's position and heading, on `side` (+1: right, r > 0; -1: left), is a
// circle the vehicle can fly for ever; it is clear when 36 points on it, at
// eta's depth, keep clearance >= 0 (fallback.hpp: outside every ridge
// margin, inside the x, y bounds). A state with a clear circle on either side
// is never trapped: turning at r_max keeps it on that circle.
double escape_turn_radius(const Constraints& c);  // m; infinite when r_max <= 0
// The smallest clearance of those points (m; -inf when r_max <= 0); clear: >= 0.
double escape_circle_clearance(const State& eta, double side, const Constraints& c);
bool escape_circle_clear(const State& eta, double side, const Constraints& c);
bool has_escape(const State& eta, const Constraints& c);

}  // namespace floe::planning
