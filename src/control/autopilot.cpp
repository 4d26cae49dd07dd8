#include "floe/control/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::control {

// Tuning, for the spec's REMUS-100 at the case study's 2 m/s (numbers from
// build-*/bin/control_tune; the closed-loop tests check the outcome):
//  1. Linearised at trim (1194.7 rpm, fins 0; central differences of the
//     model's right-hand side):
//       pitch  q̇ = −0.817 θ − 1.447 q − 2.051 δ_s      (ω_n 0.90 rad/s, ζ 0.80 open loop)
//       yaw    ṙ = −1.000 r + 1.465 δ_r                (no sway coupling: Munk terms removed)
//       surge  u̇ = −1.392 u + 0.002333 n               (τ 0.72 s, then the 1 s propeller lag)
//     plus the 0.1 s fin lag. PD on these places the pitch pair at
//     ω² = 0.817 + 2.051 k_p, 2ζω = 1.447 + 2.051 k_d and the yaw pair at
//     ω² = 1.465 k_p, 2ζω = 1 + 1.465 k_d.
//  2. Closed-loop sweeps at 20 Hz with ZOH (guidance + autopilot + model):
//     pitch and depth steps, a −10° dive, heading steps, a 100 m turn, speed
//     steps; chosen for ≤ ~5 % overshoot, no fin chattering, fast settling.
//  Result, eigenvalues of the linearised closed loop (full 15-state model with
//  the fin and propeller lags, continuous PID): pitch 3.69 rad/s, ζ 0.87 (and
//  a real pole at −5.0); yaw 1.84 rad/s, ζ 0.67; speed 1.50 rad/s, ζ 0.79;
//  the integrators add slow real poles at −0.026 … −0.030 1/s. Simulated from
//  trim: pitch step 2° → 1.8 % overshoot, 0.8 s rise (10-90 %), 1.2 s to 5 %;
//  10° → 1.0 %, 1.5 s; heading 5° → 2.4 %, 1.45 s rise; 45° (rudder
//  saturated) → 0.7 %, 7.6 s; speed +0.2 m/s → 4.5 %, 1.45 s rise, 2.0 s to 5 %.
//  The pitch integral is small because the trim feedforward carries the
//  restoring moment (with it, larger k_i only adds overshoot); the heading
//  integral removes the steady rudder of a turn (100 m turn error 0.74 → 0.46 m).
//  Derivative filters are off: the state is exact in simulation; with a
//  noisy navigation solution set derivative_filter_tau (e.g. 0.1-0.2 s).
namespace {

PidGains pid_gains(double kp, double ki, double kd, double integral_limit) {
  PidGains g;
  g.kp = kp;
  g.ki = ki;
  g.kd = kd;
  g.integral_limit = integral_limit;
  return g;
}

}  // namespace

// kp rpm per m/s, ki rpm per m; integral ≤ 300 rpm (≈ 0.5 m/s of feedforward error).
PidGains AutopilotGains::default_speed_gains() { return pid_gains(400.0, 25.0, 0.0, 300.0); }
// kp rad/rad, ki 1/s, kd s; integral ≤ 5° of fin.
PidGains AutopilotGains::default_pitch_gains() { return pid_gains(3.0, 0.1, 1.5, floe::core::deg_to_rad(5.0)); }
PidGains AutopilotGains::default_heading_gains() { return pid_gains(2.0, 0.05, 1.0, floe::core::deg_to_rad(5.0)); }

namespace {

// The PID output limits come from the actuator limits, not from the gains.
AutopilotGains with_limits(AutopilotGains g) {
  if (!(g.fin_limit > 0.0 && g.fin_limit < floe::core::kPi / 2))
    throw std::invalid_argument("autopilot: fin_limit must be in (0, pi/2)");
  if (!(g.rpm_max > 0.0)) throw std::invalid_argument("autopilot: rpm_max must be > 0");
  if (!(g.speed_feedforward >= 0.0)) throw std::invalid_argument("autopilot: speed_feedforward must be >= 0");
  if (!(g.pitch_feedforward >= 0.0)) throw std::invalid_argument("autopilot: pitch_feedforward must be >= 0");
  if (!(g.feedforward_speed_min > 0.0)) throw std::invalid_argument("autopilot: feedforward_speed_min must be > 0");
  g.speed.output_min = 0.0;
  g.speed.output_max = g.rpm_max;
  g.pitch.output_min = g.heading.output_min = -g.fin_limit;
  g.pitch.output_max = g.heading.output_max = g.fin_limit;
  return g;
}

}  // namespace

Autopilot::Autopilot(const AutopilotGains& gains)
    : gains_(with_limits(gains)),
      speed_(gains_.speed),
      pitch_(gains_.pitch, ErrorWrap::angle),
      heading_(gains_.heading, ErrorWrap::angle) {}

void Autopilot::reset() {
  speed_.reset();
  pitch_.reset();
  heading_.reset();
}

floe::core::ActuatorCommand Autopilot::update(const floe::core::MotionState& state, const GuidanceOutput& desired,
                                              double dt_s) {
  const double phi = state.eta(3), theta = state.eta(4), psi = state.eta(5);
  const double u = state.nu(0), q = state.nu(4), r = state.nu(5);
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double theta_rate = q * cphi - r * sphi;
  const double psi_rate = (q * sphi + r * cphi) / std::cos(theta);

  floe::core::ActuatorCommand cmd;
  cmd.rpm = speed_.update_from_measurement(desired.speed, u, dt_s, gains_.speed_feedforward * desired.speed);
  const double u_ff = std::max(u, gains_.feedforward_speed_min);
  const double trim = gains_.pitch_feedforward * std::sin(desired.pitch) / (u_ff * u_ff);
  cmd.stern_rad = -pitch_.update(desired.pitch - theta, theta_rate, dt_s, trim);
  cmd.rudder_rad = heading_.update(desired.heading - psi, psi_rate, dt_s);
  return cmd;
}

}  // namespace floe::control
