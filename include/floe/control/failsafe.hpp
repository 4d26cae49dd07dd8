// Under-ice failsafe that needs no planner, and the hand-back to the planner.
//
// UnderIceFailsafe produces the Reference (p̌, v̌) that floe-control's
// constant-bearing guidance and autopilot fly when the planner's output is
// too old to use. It uses only the vehicle state, the last ice draft above the
// vehicle (may be unknown), the known ridges (ellipsoids, drift included), the
// mission box and the settings below. A vehicle under ice cannot surface to
// wait out a fault, so the law is: level off at a depth that keeps the ice
// margin and the box floor, loiter on a slow circle that is clear of the
// ridges and the box faces, and never extrapolate anything.
//
// Frames and units: NED (x north, y east, z depth, positive down), m, m/s, s,
// rad; headings from north toward east, a starboard circle is clockwise seen
// from above (heading increasing).
//
// ---- Depth --------------------------------------------------------------
//   z_top    = max(box.min.z + surface_margin, d_ice + ice_clearance + ice_margin)
//   z_bottom = box.max.z − floor_margin
//   d_ice    = the deepest ice draft passed in since the failsafe engaged
//              (the fresh reading at engagement included), so the vehicle
//              never climbs toward ice it has already seen
//   target   = clamp(z_engage, z_top, z_bottom)  while the ice draft is known
//            = z_bottom                          while it is unknown (no valid,
//              fresh reading): the deepest depth that keeps above the floor with
//              its margin, i.e. the most ice clearance the box allows
//   The target only moves deeper during an episode; z_top > z_bottom (the ice
//   margin below the floor margin) gives z_bottom: the floor is a hard limit,
//   and deeper is the better side for the ice.
//   The reference depth z_r starts at the vehicle's depth at engagement and
//   moves toward the target at most at vertical_speed (so the pitch demand is
//   bounded, about atan(vertical_speed / speed) = 11° by default, within the
//   guidance pitch limit), v̌_z = dz_r/dt.
//
// ---- Horizontal: a loiter circle ----------------------------------------
// Chosen over "hold the last heading and turn away from hazards": a straight
// line always meets a box face within 424 m (283 s at 1.5 m/s), so a
// heading-holding law has to turn near a hazard again and again, each time
// deciding under pressure; a circle that has been checked clear once keeps
// the vehicle clear for as long as it is flown (re-checked every update,
// since ridges drift). R = 40 m takes about 6.5° of rudder at 1.5 m/s; the
// REMUS-100's tightest turn (15° rudder) has a radius of 19.4 m at 2 m/s and
// 20.9 m at 1.5 m/s (test/unit/vehicle/turning_test.cpp).
//   Safe circle (centre C, radius R = loiter_radius): the whole disk is
//   clear, i.e. C is at least R + box_margin from each x/y face of the box and
//   at least R + ridge_margin (3-D distance) from every ridge at each depth of
//   the band from the vehicle's depth to the target (±1 m; its ends, quarter
//   points and the depth nearest the ridge's centre, where its horizontal
//   section is largest). Ridge distances use the bounds
//   (√value − 1)·[min, max semi-axis] and Ridge::distance (exact) between them.
//   Choice at engagement (and again whenever the circle stops being safe):
//   candidates are the two circles tangent to the vehicle's track
//   (C = p + R·[cos, sin](ψ ± π/2), starboard first) and a grid of spacing
//   centre_spacing over the box. Ranked: safe, with the vehicle on or outside
//   it (it joins from outside, so an overshoot falls inside the clear disk)
//   and a straight run from the vehicle that gets no closer to a ridge than
//   min(ridge_margin, its current clearance); then the same from inside; then
//   safe; then (none safe: a box too small) the largest clearance, looked
//   for again every second. Within a rank the centre nearest a tangent
//   circle wins, in that circle's direction.
//   Course to fly (Nelson's circular vector field, d = |p − C|, γ = bearing
//   from C to the vehicle, λ = +1 starboard / −1 port, k = convergence_gain):
//     χ = γ + λ (π/2 + atan(k (d − R)))
//   heads straight for C far away, converges onto the circle, and is tangent
//   on it. Outside the box χ instead points at the nearest point of the box
//   shrunk by box_margin (straight back in). Turns larger than 90° are made
//   toward the side whose turning circle (radius turn_radius) is clearer
//   when the shorter side's is not clear (kept until the turn is under 45°).
//   Reference: the heading command is limited to within max_heading_error of
//   the vehicle's heading, ψ_c = ψ + sat(χ − ψ), so the rudder is never held
//   hard over (heading PID: k_p·6° ≈ 12° below the 15° fin limit, less the
//   rate term while turning); then
//     p̌ = [x, y, z_r],  v̌ = [speed·cos ψ_c, speed·sin ψ_c, dz_r/dt]
//   anchored at the vehicle's own position: the guidance sees no horizontal
//   position error, flies heading ψ_c at the failsafe speed, and nothing is
//   ever extrapolated (p̌ stays within |z − z_r| of the vehicle).
//
// ---- Hand-back ------------------------------------------------------------
// HandBack blends the failsafe reference into the planner's over
// handback_time T once fresh planner output returns:
//   w(s) = 3 s² − 2 s³, s = (t − t_0)/T ∈ [0, 1],
//   p̌ = (1 − w) p̌_fs + w p̌_planner,  v̌ = (1 − w) v̌_fs + w v̌_planner.
// w is C¹ with |dw/dt| ≤ 1.5/T, so over one control period dt the reference
// moves at most max(|Δp̌_fs|, |Δp̌_planner|) + 1.5 dt/T · |p̌_planner − p̌_fs|
// (T = 10 s at 20 Hz: 7.5 mm per metre of gap per tick): no step.
//
// ---- FailsafeSupervisor ---------------------------------------------------
// What floe-control calls: it owns the input ages of the planner reference
// and the ice draft, the failsafe and the hand-back, and returns each control
// tick's reference and mode:
//   waiting   no planner reference yet and t ≤ startup_grace: no reference
//             (floe-control then commands nothing, as before the first one);
//   planner   the planner reference is fresh: advance(reference, age), age = t − stamp
//             (p̌ + v̌·age, or along the planner's arc when it carries rates,
//             and along the STP's plan when it carries one; within
//             ±reference_max_age, or the plan's span when follow_horizon:
//             a bounded extrapolation, or the plan the STP would keep flying);
//   failsafe  the planner reference is stale (or never came after the grace);
//   handback  fresh planner output again: blending for handback_time, then
//             planner. A stale reference during the blend goes straight back
//             to failsafe (the safe direction may step).
//
// Errors: the constructors throw std::invalid_argument for settings out of
// range (each one named), a box with min ≥ max, or a ridge with a
// non-positive semi-axis; update() throws std::invalid_argument for a
// non-finite state or time.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "floe/control/reference.hpp"
#include "floe/core/input_age.hpp"
#include "floe/core/vehicle_types.hpp"
#include "floe/world/box.hpp"
#include "floe/world/ridge.hpp"

namespace floe::control {

struct FailsafeSettings {
  double speed = 1.5;                                          // horizontal reference speed (m/s), (0, 3]
  double loiter_radius = 40.0;                                 // R (m), > 0
  double ice_clearance = 5.0;                                  // required a_ice (m), >= 0 (a_ice,max)
  double ice_margin = 1.0;                                     // m kept below the ice clearance, >= 0
  double surface_margin = 1.0;                                 // m below the box top, >= 0
  double floor_margin = 2.0;                                   // m above the box floor, >= 0
  double box_margin = 10.0;                                    // m from the x/y faces to the circle, >= 0
  double ridge_margin = 10.0;                                  // m from every ridge to the circle, >= 0
  double vertical_speed = 0.3;                                 // m/s the reference depth moves at most, > 0
  double max_heading_error = floe::core::deg_to_rad(6.0);      // |ψ_c − ψ| (rad), (0, π/2)
  double turn_radius = 25.0;                                   // m, the vehicle's turn at that error, > 0
  double convergence_gain = 0.05;                              // k (1/m), > 0
  double centre_spacing = 10.0;                                // candidate grid (m), > 0
};

// Throws std::invalid_argument naming the first bad setting.
void validate(const FailsafeSettings& s);

class UnderIceFailsafe {
 public:
  enum class Direction { starboard, port };

  UnderIceFailsafe(const FailsafeSettings& settings, const floe::world::MissionBox& box,
                   std::vector<floe::world::Ridge> ridges);

  // The known ridges (e.g. from detections); takes effect at the next update.
  void set_ridges(std::vector<floe::world::Ridge> ridges);

  // Starts an episode at mission time t_s: latches the depth target, chooses
  // the circle. ice_draft_m: the last valid ice draft above the vehicle (m,
  // t_ice = vehicle depth − ice altitude) if fresh, else nullopt.
  void engage(double t_s, const floe::core::MotionState& state, std::optional<double> ice_draft_m);
  // Ends the episode (the next update() engages again).
  void disengage() { engaged_ = false; }
  bool engaged() const { return engaged_; }

  // The reference for time t_s (engages first when not engaged). Call at the
  // control rate; dt is taken from the previous call.
  Reference update(double t_s, const floe::core::MotionState& state, std::optional<double> ice_draft_m);

  // ---- the episode's state, for logs and tests ----
  double target_depth() const { return target_depth_; }
  double reference_depth() const { return z_ref_; }
  const Eigen::Vector2d& centre() const { return centre_; }
  Direction direction() const { return direction_; }
  bool circle_safe() const { return circle_safe_; }   // false: the best available, not clear
  bool ice_known() const { return ice_known_; }
  int circle_changes() const { return circle_changes_; }  // changes of centre after the first choice
  double commanded_heading() const { return heading_cmd_; }

  // Depth band limits for an ice draft (nullopt: unknown), as in the law.
  double top_depth(std::optional<double> ice_draft_m) const;
  double bottom_depth() const;

  // Minimum clearance (m) of a circle from the ridges at depths [z_lo, z_hi]
  // at time t_s, minus nothing (+inf without ridges); and the margin score
  // min(ridge clearance − ridge_margin, box clearance − box_margin) >= 0 for
  // a safe circle.
  double circle_score(const Eigen::Vector2d& centre, double z_lo, double z_hi, double t_s) const;

  const FailsafeSettings& settings() const { return settings_; }
  const floe::world::MissionBox& box() const { return box_; }
  const std::vector<floe::world::Ridge>& ridges() const { return ridges_; }

 private:
  double ridge_clearance(const Eigen::Vector2d& q, double z_lo, double z_hi, double t_s, double needed) const;
  double box_clearance(const Eigen::Vector2d& q) const;
  void choose_circle(double t_s, const floe::core::MotionState& state, double z_lo, double z_hi);
  void update_target(std::optional<double> ice_draft_m);

  FailsafeSettings settings_;
  floe::world::MissionBox box_;
  std::vector<floe::world::Ridge> ridges_;

  bool engaged_ = false;
  double t_prev_ = 0.0;
  double z_engage_ = 0.0;
  double target_depth_ = 0.0;
  double z_ref_ = 0.0;
  std::optional<double> deepest_draft_;  // deepest draft seen this episode (m)
  bool ice_known_ = false;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  Direction direction_ = Direction::starboard;
  bool circle_safe_ = false;
  double chosen_at_ = 0.0;  // when the circle was last chosen (s)
  int circle_changes_ = 0;
  int turn_side_ = 0;  // latched side of a large turn: +1 starboard, −1 port, 0 none
  double heading_cmd_ = 0.0;
};

class HandBack {
 public:
  // handback_time_s > 0 (std::invalid_argument otherwise).
  explicit HandBack(double handback_time_s);
  void start(double t_s) { t0_ = t_s; }
  // w(t) ∈ [0, 1]; 1 once the blend is over.
  double weight(double t_s) const;
  bool done(double t_s) const { return t_s >= t0_ + time_; }
  Reference blend(double t_s, const Reference& failsafe, const Reference& planner) const;
  double time() const { return time_; }

 private:
  double time_;
  double t0_ = 0.0;
};

struct FailsafeConfig {
  FailsafeSettings settings;
  double reference_max_age = floe::core::default_max_age(5.0);    // s: the STP at 5 Hz -> 0.7 s
  double ice_max_age = floe::core::default_max_age(1.0);          // s: the DVL at 1 Hz -> 3 s
  double startup_grace = 30.0;                                    // s: no reference yet is not a fault until then
  double handback_time = 10.0;                                    // s
  // A planner reference that carries the STP's plan (Reference::horizon) stays
  // usable up to max(reference_max_age, its horizon span) old (10 steps at 5 Hz:
  // 2 s), followed along the plan; false: reference_max_age for every reference.
  bool follow_horizon = true;
};

class FailsafeSupervisor {
 public:
  enum class Mode { waiting, planner, failsafe, handback };

  struct Event {
    double t_s = 0.0;
    Mode from = Mode::waiting;
    Mode to = Mode::waiting;
    std::string text;  // one line, e.g. "failsafe engaged: planner reference stale since 12.70 s"
  };

  struct Output {
    std::optional<Reference> reference;  // nullopt only in `waiting`
    Mode mode = Mode::waiting;
    double reference_age_s = 0.0;        // age of the planner reference (+inf before the first)
    std::vector<Event> events;           // mode changes at this update
  };

  // Throws std::invalid_argument on invalid settings or ages (named).
  FailsafeSupervisor(const FailsafeConfig& config, const floe::world::MissionBox& box,
                     std::vector<floe::world::Ridge> ridges, double start_s = 0.0);

  // On receipt of a planner reference (its own time stamp and p̌, v̌ at it),
  // with the consumer's mission time now if known. False when refused
  // (non-finite, older than the newest, or more than the age limit ahead of now).
  bool planner_reference(double stamp_s, const Reference& reference, std::optional<double> now_s = std::nullopt);
  // On receipt of a VALID ice altitude: its time stamp and the ice draft
  // t_ice = vehicle_depth − altitude (m). Invalid readings are not passed in.
  bool ice_draft(double stamp_s, double draft_m, std::optional<double> now_s = std::nullopt);
  void set_ridges(std::vector<floe::world::Ridge> ridges) { failsafe_.set_ridges(std::move(ridges)); }

  // One control tick at mission time t_s with the vehicle state.
  Output update(double t_s, const floe::core::MotionState& state);

  Mode mode() const { return mode_; }
  double time_in_failsafe() const { return time_in_failsafe_; }  // s in failsafe or handback
  int engagements() const { return engagements_; }
  const UnderIceFailsafe& failsafe() const { return failsafe_; }
  const floe::core::InputAge& reference_age() const { return reference_age_; }
  const floe::core::InputAge& ice_age() const { return ice_age_; }

 private:
  FailsafeConfig config_;
  UnderIceFailsafe failsafe_;
  HandBack handback_;
  floe::core::InputAge reference_age_;
  floe::core::InputAge ice_age_;
  std::optional<Reference> planner_;
  std::optional<double> planner_stamp_;
  std::optional<double> draft_;
  Mode mode_ = Mode::waiting;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  double time_in_failsafe_ = 0.0;
  int engagements_ = 0;
};

const char* to_string(FailsafeSupervisor::Mode mode);  // "waiting", "planner", "failsafe", "handback"

}  // namespace floe::control
