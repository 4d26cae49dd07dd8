// Constant-bearing (CB) guidance: the vehicle (interceptor) closes on the
// planner position (target) on a collision course (paper Sec. 3.4, eq. 8).
//
// Frames and units: NED {n} (x north, y east, z down = depth), metres,
// seconds, radians. Pitch θ > 0 is nose up (REMUS convention); heading ψ is
// measured from north toward east.
//
//   p̃     = p − p̌                                   position error (m)
//   v_d   = v̌ − U_a,max · p̃ / sqrt(p̃ᵀp̃ + Δ²)          desired NED velocity (m/s)   (8)
//   U_d   = ‖v_d‖                                     desired speed (m/s)
//   θ_d   = sat_θmax( −atan2(v_d,z, ‖v_d,xy‖) + I )    desired pitch (rad)
//   I     = κ_i ∫ p̃_z dt, |I| ≤ integral_limit        depth integral term (rad), see anti-windup
//   ψ_d   = atan2(v_d,y, v_d,x)                       desired heading (rad, (−π, π])
//
// Sign of the pitch terms. z is down, so descending (v_d,z > 0) gives a
// negative geometric pitch (nose down), as REMUS needs. p̃_z > 0 means the
// vehicle is deeper than the reference; I then grows and raises θ_d (nose up),
// so the vehicle climbs back: "+ κ_i ∫ p̃_z" is the restoring sign. The paper
// adds I to cancel a non-zero angle of attack (the path angle differs from θ).
//
// Degenerate geometry (documented choices):
//  - −atan2(v_z, h) with h = ‖v_d,xy‖ ≥ 0 equals the paper's −atan(v_z/h) for
//    h > 0 and is defined for h = 0: ∓π/2 for a purely vertical v_d (then the
//    pitch limit clamps it to ∓θ_max, i.e. the saturated pitch keeps the sign
//    of −v_d,z), and 0 when v_d = 0.
//  - When h < min_horizontal_speed the heading is undefined; ψ_d holds its last
//    value (the initial heading given to the constructor / reset() before any
//    horizontal velocity has been seen). No NaN is ever produced.
//
// Anti-windup of I: I is clamped to ±integral_limit; it integrates only while
// |p̃_z| ≤ integral_zone (the integral is there for the slip, a slowly varying
// bias, not for depth transients: integrating a 3 m depth step with the
// paper's κ_i stores ≈ 4° of pitch and overshoots by 0.4 m, see
// test/bench/control/control_tune.cpp); and it is not integrated further while
// θ_d is held at the pitch limit in the direction the integrand would push it
// (conditional integration).
#pragma once

#include "floe/core/angles.hpp"

#include <Eigen/Core>

namespace floe::control {

struct GuidanceParams {
  double approach_speed_max = 1.0;                        // U_a,max (m/s), > 0 (paper 4.3)
  double delta = 5.0;                                     // Δ (m), > 0 (paper 4.3)
  double kappa_i = 0.003;                                 // κ_i (rad/(m s)), >= 0 (paper 4.3)
  double integral_limit = floe::core::deg_to_rad(5.0);    // bound on |κ_i ∫ p̃_z dt| (rad), >= 0
  double integral_zone = 1.0;                             // integrate only while |p̃_z| ≤ this (m), > 0
  double pitch_limit = floe::core::deg_to_rad(15.0);      // |θ_d| ≤ this (rad); the planners' ±15°
  double min_horizontal_speed = 1e-3;                     // m/s; below it ψ_d is held
};

struct GuidanceOutput {
  Eigen::Vector3d v_desired = Eigen::Vector3d::Zero();       // v_d^n, NED (m/s)
  double speed = 0.0;                                        // U_d (m/s)
  double pitch = 0.0;                                        // θ_d (rad), + nose up, within ±pitch_limit
  double heading = 0.0;                                      // ψ_d (rad), (−π, π]
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();  // p̃ = p − p̌, NED (m)
  double pitch_integral = 0.0;                               // I (rad), the integral part of θ_d
  bool heading_held = false;                                 // true when ‖v_d,xy‖ < min_horizontal_speed
};

class ConstantBearingGuidance {
 public:
  // Throws std::invalid_argument for non-positive U_a,max or Δ, negative κ_i or
  // integral limit, a pitch limit outside (0, π/2), or min_horizontal_speed <= 0.
  explicit ConstantBearingGuidance(const GuidanceParams& params = {}, double initial_heading_rad = 0.0);

  // One guidance step. p: vehicle NED position (m); p_ref, v_ref: planner
  // position (m) and velocity (m/s), NED; dt_s >= 0: time since the previous
  // call (s), used only for the integral (the first call may pass 0).
  GuidanceOutput update(const Eigen::Vector3d& p, const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref,
                        double dt_s);

  // Clears the integral; the held heading becomes initial_heading_rad.
  void reset(double initial_heading_rad = 0.0);

  const GuidanceParams& params() const { return params_; }
  double pitch_integral() const { return integral_; }

 private:
  GuidanceParams params_;
  double integral_ = 0.0;  // I (rad)
  double heading_ = 0.0;   // last defined ψ_d (rad)
};

}  // namespace floe::control
