// Reference trajectories for the guidance: the planner position p̌ and
// velocity v̌ (paper Sec. 3.4). ScriptedReference produces analytic ones for
// tests and for missions run without the planners.
//
// Frames and units: NED (x north, y east, z down = depth), m, m/s, s, rad.
// Headings are measured from north toward east; a STARBOARD turn is clockwise
// seen from above (heading increases), PORT counter-clockwise.
//
// Kinds (U = speed along the path, τ = max(0, t − start_time); for
// t < start_time the reference rests at its start point with v̌ = 0):
//  - line:      p̌ = start + U τ [cos ψ0, sin ψ0, 0].
//  - turn:      a circle of radius R through start with initial heading ψ0,
//               turning to `direction`: heading ψ(τ) = ψ0 + s U τ / R
//               (s = +1 starboard, −1 port), constant depth start.z.
//  - dive:      straight in heading ψ0 at flight-path angle γ = pitch (+ up,
//               so ż = −U sin γ and the horizontal speed is U cos γ) until
//               the depth reaches depth_max (γ < 0) or depth_min (γ > 0), then
//               level at that depth with horizontal speed U. With yoyo the
//               depth instead bounces between the limits (a triangle wave,
//               horizontal speed U cos γ throughout).
//  - lawnmower: parallel legs along `along` (north: legs along x; east: along
//               y) inside the box [box_min, box_max] (x, y), spaced `spacing`
//               apart across it starting at the box_min edge, joined by
//               semicircles of radius spacing/2, at constant depth. Legs run
//               from spacing/2 inside one box edge to spacing/2 inside the
//               other, so the turns stay inside the box. `legs` (0: as many
//               as fit) legs are flown; afterwards the reference rests at the
//               end of the last leg with v̌ = 0. Mind the vehicle: REMUS-100 at
//               2 m/s tracks turns of radius ≳ 25 m (spacing ≥ 50 m: 0.8 m RMS
//               in the closed-loop test); at spacing 30 m the error reaches 12 m.
// Position and velocity are continuous in t except at the rest/move switch
// (start_time, and the end of a lawnmower), where v̌ steps.
#pragma once

#include "floe/core/angles.hpp"

#include <Eigen/Core>
#include <vector>

namespace floe::control {

struct Reference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // p̌, NED (m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // v̌, NED (m/s)
  // The planner's pitch and yaw rates q, r (rad/s) in force from the
  // reference's time on (the STP's input; 0: a straight reference).
  double pitch_rate = 0.0;
  double yaw_rate = 0.0;
  // The planner's plan in force from the reference's time (may be empty):
  // horizon[k] = [u (m/s), q (rad/s), r (rad/s)] over [k, k+1)·horizon_dt
  // (horizon[0] is the input above). It lets the reference be followed past
  // its first step when the next references are lost or late.
  std::vector<Eigen::Vector3d> horizon;
  double horizon_dt = 0.0;  // s
  // How far the horizon reaches: steps · dt (s), 0 without one.
  double horizon_span() const { return static_cast<double>(horizon.size()) * horizon_dt; }
};

// The reference age_s seconds on (age_s may be negative). With both rates 0
// and no horizon: p̌ + v̌ age_s, v̌ unchanged. Otherwise along the planners'
// model (planning/model.hpp): speed u = |v̌|, pitch θ = atan2(−v̌_z, |v̌_xy|),
// heading ψ = atan2(v̌_y, v̌_x), and
//   ẋ = u cosψ cosθ, ẏ = u sinψ cosθ, ż = −u sinθ, θ̇ = q, ψ̇ = r / cosθ
// advanced by classical RK4 steps, the step floe-stp advances its planner
// state with between cycles: for age_s within the first step (to dt + 1 µs; or
// without a horizon), one step of length age_s with the reference's rates held; past
// it, one full step with them and then one step per horizon input k ≥ 1
// (its u, q, r; the last one shortened to end at age_s; past the end of the
// horizon the last input is held). So a 20 Hz controller tracks the
// planner's arc between 5 Hz references, not its tangent (the tangent's
// velocity steps at every new reference, and the pitch loop answers each
// step with a fin step), and keeps following the STP's plan when references
// are lost. The result carries the rates in force at age_s and no horizon.
Reference advance(const Reference& reference, double age_s);

enum class ReferenceKind { line, turn, dive, lawnmower };
enum class TurnDirection { starboard, port };
enum class LawnmowerAxis { north, east };

struct ScriptedReferenceSpec {
  ReferenceKind kind = ReferenceKind::line;
  double start_time = 0.0;  // s
  double speed = 2.0;       // U (m/s), >= 0

  // line, turn, dive: start point and initial heading.
  Eigen::Vector3d start{20.0, 20.0, 12.0};        // NED (m); the case-study start
  double heading = floe::core::deg_to_rad(45.0);  // ψ0 (rad)

  // turn
  double radius = 100.0;  // R (m), > 0
  TurnDirection direction = TurnDirection::starboard;

  // dive
  double pitch = floe::core::deg_to_rad(-10.0);  // γ (rad), + nose up (climb), |γ| < π/2
  double depth_min = 0.0;                        // m; start.z must lie in [depth_min, depth_max]
  double depth_max = 30.0;                       // m
  bool yoyo = false;

  // lawnmower
  Eigen::Vector2d box_min{0.0, 0.0};      // [x, y] (m)
  Eigen::Vector2d box_max{300.0, 300.0};  // [x, y] (m)
  double spacing = 50.0;                  // m, > 0 (turn radius spacing/2)
  int legs = 0;                           // 0: as many as fit
  LawnmowerAxis along = LawnmowerAxis::north;
  double depth = 12.0;  // m
};

// The circle of a turn given by centre (NED x, y, m), depth, the bearing of the
// start point seen from the centre (rad, from north toward east), radius and
// direction, as the start point and heading the spec uses.
void turn_from_centre(ScriptedReferenceSpec& spec, const Eigen::Vector2d& centre, double depth,
                      double start_bearing_rad);

class ScriptedReference {
 public:
  // Throws std::invalid_argument for an inconsistent spec (negative speed,
  // radius or spacing <= 0, start depth outside the dive limits, a box too small
  // for one leg, ...).
  explicit ScriptedReference(const ScriptedReferenceSpec& spec);

  Reference at(double t_s) const;

  const ScriptedReferenceSpec& spec() const { return spec_; }
  // Total path length for a lawnmower (m); infinity for the other kinds.
  double path_length() const;

 private:
  // A horizontal path piece: a line (curvature 0) or a circular arc.
  struct Segment {
    Eigen::Vector2d start;  // [x, y] (m)
    double heading;         // at the start (rad)
    double curvature;       // dψ/ds (1/m); > 0 starboard
    double s0;              // arc length at its start (m)
    double length;          // m (infinity for the last piece of an endless path)
  };
  // Horizontal position, unit tangent, at arc length s.
  void horizontal_at(double s, Eigen::Vector2d& xy, Eigen::Vector2d& tangent) const;

  ScriptedReferenceSpec spec_;
  std::vector<Segment> segments_;
  double dive_level_time_ = 0.0;  // τ at which a non-yoyo dive levels off (s)
};

}  // namespace floe::control
