// Speed, pitch and heading autopilot for the REMUS-100 (paper Sec. 4.3: PID
// on speed, pitch and heading, tracking the guidance output).
//
// Inputs: MotionState (η = [x y z φ θ ψ] NED m / rad, ν = [u v w p q r] body
// m/s, rad/s) and the guidance output (U_d m/s, θ_d rad + nose up, ψ_d rad).
// Output: ActuatorCommand (rudder, stern plane in rad; propeller rpm).
//
//   n_c   = sat_[0, n_max]( k_ff·U_d + PID_u(U_d − u) )              speed → rpm
//   δ_s,c = −sat_±δmax( c_θ sin θ_d / max(u, u_min)² + PID_θ(θ_d − θ; θ̇) )   pitch → stern plane
//   δ_r,c =  sat_±δmax( PID_ψ(wrap(ψ_d − ψ); ψ̇) )                     heading → rudder
//
// Signs (shared/spec/remus100.md §8): δ_s > 0 pitches the nose DOWN, so the
// pitch loop computes a nose-up fin angle and the stern command is its
// negative; δ_r > 0 turns to starboard (ψ increases), so the rudder has the
// sign of the heading error. The heading error is wrapped to (−π, π] (ψ from
// the model is not wrapped). k_ff = 1000/1.6741 rpm per m/s is the steady
// speed map of spec §9 (u ≈ 1.674 m/s per 1000 rpm, within 3 % down to 0.5 m/s);
// the speed PID removes the rest. The pitch feedforward c_θ sin θ_d / u²
// holds the restoring moment z_g W sin θ_d with the stern planes, whose moment
// is −x_s·½ρA_sC_Lδs·u²·δ (spec §6.2-6.3, §6.6):
//   c_θ = z_g W / (0.8 m · 4.77603 kg/m) = 6.08797 / 3.82082 = 1.5934 m²/s²,
// so at 2 m/s holding θ = −10° needs δ_s = +4.0° (spec §9: +5° gives −12.7°).
// Without it the pitch loop leaves (0.82/(0.82 + 2.05 k_p)) of the step to the
// slow integral (linearised at 2 m/s: q̇ = −0.82 θ − 1.45 q − 2.05 δ_s).
// Derivative on the measurement uses the Euler-angle rates from ν:
//   θ̇ = q cos φ − r sin φ,  ψ̇ = (q sin φ + r cos φ)/cos θ.
// The speed loop's rate (if k_d > 0) is the backward difference of u.
//
// The output limits of the three PidGains are set by the Autopilot from
// fin_limit and rpm_max (whatever the structs hold there is replaced).
#pragma once

#include "floe/control/guidance.hpp"
#include "floe/control/pid.hpp"
#include "floe/core/angles.hpp"
#include "floe/core/vehicle_types.hpp"

namespace floe::control {

// Default gains tuned for the REMUS-100 model; see autopilot.cpp and the
// closed-loop tests for how and what they achieve.
struct AutopilotGains {
  PidGains speed = default_speed_gains();      // error m/s → rpm
  PidGains pitch = default_pitch_gains();      // error rad → nose-up fin angle rad (= −δ_s)
  PidGains heading = default_heading_gains();  // error rad → rudder rad
  double fin_limit = floe::core::deg_to_rad(15.0);  // |δ_r,c|, |δ_s,c| ≤ this (rad)
  double rpm_max = 1525.0;                          // n_c ∈ [0, rpm_max] (rpm)
  double speed_feedforward = 1000.0 / 1.6741;       // k_ff (rpm per m/s), spec §9
  double pitch_feedforward = 1.5934;                // c_θ (m²/s²); 0 disables
  double feedforward_speed_min = 1.0;               // u_min (m/s) in the pitch feedforward, > 0

  static PidGains default_speed_gains();
  static PidGains default_pitch_gains();
  static PidGains default_heading_gains();
};

class Autopilot {
 public:
  // Throws std::invalid_argument for a fin limit outside (0, π/2), rpm_max <= 0,
  // a negative feedforward, feedforward_speed_min <= 0, or invalid PID gains.
  explicit Autopilot(const AutopilotGains& gains = {});

  // One control step; dt_s (s) is the time since the previous call.
  floe::core::ActuatorCommand update(const floe::core::MotionState& state, const GuidanceOutput& desired,
                                     double dt_s);
  void reset();

  const AutopilotGains& gains() const { return gains_; }
  const Pid& speed_loop() const { return speed_; }
  const Pid& pitch_loop() const { return pitch_; }
  const Pid& heading_loop() const { return heading_; }

 private:
  AutopilotGains gains_;
  Pid speed_;
  Pid pitch_;
  Pid heading_;
};

}  // namespace floe::control
