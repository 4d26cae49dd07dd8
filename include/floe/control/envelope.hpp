// Closed-loop maneuvering envelope: the REMUS-100 model (CVODE, as in
// floe-sim) flown by the same ConstantBearingGuidance + Autopilot floe-control
// runs, at the control rate with a zero-order hold on the commands; and the
// planner bounds that follow from it.
//
// Experiments (each starts in straight, level flight at the speed in question):
//  - max turn: the autopilot with the heading setpoint held 90 deg ahead of
//    the vehicle (rudder at its limit) and the speed setpoint U: steady yaw
//    rate, radius, rpm, both directions (the smaller |r| is reported).
//  - max pitch: the autopilot with pitch setpoint +-pitch_probe (stern planes
//    at their limit): the steady pitch the fins hold at U.
//  - pitch-rate ramp: settled at theta_d = -theta_b, then theta_d ramps to
//    +theta_b at rate q_d. q_unsaturated is the largest q_d (bisection) flown
//    without the stern command reaching its limit; at the recommended q the
//    pitch-rate response is fitted (first order) and the steady lag of theta
//    behind theta_d measured.
//  - turn tracking: guidance + autopilot on a reference that runs straight,
//    then turns onto a circle at the recommended yaw rate (radius U/r): the
//    yaw-rate response (first order), the steady tracking error in the turn,
//    split into along-track lag and cross-track offset.
//  - yo-yo: guidance + autopilot on ScriptedReference's dive yo-yo at the
//    recommended pitch bound: tracking error, the depth-rate response to the
//    first dive (first order), stern-plane sign changes (deadband 0.05 deg).
//
// Recommended planner bounds (margin m, planned speeds [U_lo, U_hi]):
//   r     = +-m * r_max(U_lo)              full-rudder steady yaw rate, speed held
//   q     = +-m * q_unsaturated(U_lo)      fastest pitch ramp without stern saturation
//   theta = +-min(pitch_limit, m * theta_max(U_lo))   guidance limit or fin authority
//   u     = [u_min, u_max]: u_min the lowest grid speed (interpolated) at which
//           m * theta_max(u) still reaches the theta bound, u_max the straight
//           speed at m * rpm_max (rpm headroom for the speed loop)
// U_lo is used because fin authority grows with speed (about U^2): a bound
// that holds at the slowest planned speed holds over the whole range.
#pragma once

#include <vector>

#include "floe/control/autopilot.hpp"
#include "floe/control/guidance.hpp"
#include "floe/core/angles.hpp"
#include "floe/core/vehicle_types.hpp"
#include "floe/vehicle/envelope.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"

namespace floe::control {

struct ClosedLoopOptions {
  double rate = 20.0;                    // Hz, control rate (ZOH)
  std::vector<double> speeds{1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5};  // m/s, max turn / max pitch grid
  double planned_speed_lo = 2.0;         // m/s, U_lo
  double planned_speed_hi = 2.0;         // m/s, U_hi
  double margin = 0.8;                   // m in (0, 1]
  double pitch_probe = floe::core::deg_to_rad(45.0);  // rad: the max-pitch setpoint
  double settle_s = 20.0;                // s before a maneuver starts
  double steady_s = 40.0;                // s a steady maneuver is held
  double steady_window_s = 5.0;          // s averaged at the end
  double depth = 50.0;                   // m (the model has no surface)
};

struct SpeedLimits {
  double speed = 0.0;          // U setpoint (m/s)
  double max_yaw_rate = 0.0;   // rad/s, min over starboard/port of the steady |r|
  double min_radius = 0.0;     // m, U / max_yaw_rate
  double turn_speed = 0.0;     // steady U in that turn (m/s)
  double turn_rpm = 0.0;       // steady rpm command in that turn
  double max_pitch = 0.0;      // rad, min over up/down of the steady |theta| with the fins at the limit
  bool pitch_fin_limited = false;  // the stern planes were at their limit (else the probe was reached)
};

struct PitchRateResult {
  double speed = 0.0;           // m/s
  double pitch_bound = 0.0;     // theta_b (rad)
  double q_unsaturated = 0.0;   // rad/s
  double q_test = 0.0;          // rad/s, the ramp rate of the fit
  vehicle::FirstOrderFit fit;   // q after the ramp starts
  double lag = 0.0;             // steady theta_d - theta during the ramp (rad)
  double lag_s = 0.0;           // lag / q_test (s)
  double max_stern = 0.0;       // largest |stern command| during the test ramp (rad)
};

struct TurnTracking {
  double speed = 0.0;           // m/s
  double radius = 0.0;          // reference turn radius (m)
  double yaw_rate = 0.0;        // reference yaw rate U/R (rad/s)
  vehicle::FirstOrderFit fit;   // vehicle r after the reference starts turning
  double rms_error = 0.0;       // m, 3-D, steady part of the turn
  double max_error = 0.0;       // m
  double along_lag = 0.0;       // m, mean distance behind the reference along its velocity
  double lag_s = 0.0;           // along_lag / U (s)
  double cross_offset = 0.0;    // m, mean horizontal offset outward of the turn
  double max_rudder = 0.0;      // rad, largest |rudder command| in the turn
  double rudder_saturated = 0.0;  // share of the turn with the rudder command at its limit
  double stern_sign_changes_per_min = 0.0;  // in the turn (level: the depth loop alone), deadband 0.05 deg
};

struct YoyoTracking {
  double speed = 0.0;           // m/s
  double pitch = 0.0;           // reference flight-path angle magnitude (rad)
  double depth_rate = 0.0;      // reference |z'| (m/s)
  vehicle::FirstOrderFit fit;   // vehicle z' after the first dive starts
  double rms_error = 0.0;       // m, 3-D, after the settle time
  double max_error = 0.0;       // m
  double stern_sign_changes_per_min = 0.0;  // deadband 0.05 deg
  double max_stern = 0.0;       // rad
};

struct PlannerBounds {
  double margin = 0.0;
  double r = 0.0;            // rad/s, symmetric
  double q = 0.0;            // rad/s, symmetric
  double theta = 0.0;        // rad, symmetric
  double u_min = 0.0, u_max = 0.0;  // m/s
  bool theta_from_guidance = false;  // theta = guidance pitch_limit (the fins could hold more)
};

struct ClosedLoopEnvelope {
  std::vector<SpeedLimits> speeds;  // the grid
  SpeedLimits planned;              // at U_lo
  PitchRateResult pitch_rate;       // at U_lo
  TurnTracking turn;                // at U_lo, recommended r
  YoyoTracking yoyo;                // at U_lo, recommended theta
  PlannerBounds bounds;
};

// One max-turn / max-pitch point at speed U.
SpeedLimits speed_limits(const vehicle::Remus100& model, const vehicle::IntegratorOptions& integrator,
                         const AutopilotGains& gains, double speed,
                         const ClosedLoopOptions& options);

// Guidance + autopilot on a reference that runs straight north for
// options.settle_s, then turns to starboard at yaw rate r (radius speed / r),
// flown for options.steady_s; the steady part is its second half.
TurnTracking turn_tracking(const vehicle::Remus100& model, const vehicle::IntegratorOptions& integrator,
                           const GuidanceParams& guidance, const AutopilotGains& gains, double speed, double yaw_rate,
                           const ClosedLoopOptions& options);

// The whole closed-loop envelope and the bounds. std::invalid_argument for
// bad options (rate <= 0, margin outside (0, 1], planned speeds not
// 0 < lo <= hi, a speed beyond the model's reach, empty grid).
ClosedLoopEnvelope closed_loop_envelope(const vehicle::Remus100& model, const vehicle::IntegratorOptions& integrator,
                                        const GuidanceParams& guidance, const AutopilotGains& gains,
                                        const ClosedLoopOptions& options);

}  // namespace floe::control
