// Actuator activity of a run: how often the fins reverse and how long they sit
// at their limits, from the time series of actuator commands (what
// floe-control sent; commands are held until the next sample).
//
//  - Sign changes. A command's sign is +1 above +deadband, -1 below
//    -deadband, and none inside the band; a change is counted when a signed
//    sample differs from the last signed one. Samples inside the band keep
//    the last sign, so noise around zero (a fin hovering at +-0.01 deg) is
//    not counted, while a real reversal through the band is counted once.
//    Default deadband 0.05 deg (0.3 % of the 15 deg limit), the threshold the
//    closed-loop tests and `floe vehicle envelope` use.
//  - Saturation. A fin is saturated while |delta| >= limit - 1e-3 rad (the
//    autopilot clamps its output exactly to the limit; the tolerance also
//    catches a limit given in degrees and converted). The propeller is
//    saturated while n >= rpm_max - 1e-3 rpm.
//  - Time weighting. Sample i holds over [t_i, t_{i+1}); the window is
//    [t_first, t_last], so the last sample carries no time. Shares are of
//    that window; rates are per minute of it.
#pragma once

#include <vector>

#include "floe/core/angles.hpp"

namespace floe::report {

struct ActuatorSample {
  double t = 0.0;           // s
  double rudder_rad = 0.0;  // delta_r,c
  double stern_rad = 0.0;   // delta_s,c
  double rpm = 0.0;         // n_c
};

struct ActuatorLimits {
  double rudder_max = floe::core::deg_to_rad(15.0);  // rad
  double stern_max = floe::core::deg_to_rad(15.0);   // rad
  double rpm_max = 1525.0;                           // rpm
  double deadband = floe::core::deg_to_rad(0.05);    // rad, >= 0
  double fin_saturation_tolerance = 1e-3;            // rad
  double rpm_saturation_tolerance = 1e-3;            // rpm
};

struct FinActivity {
  int sign_changes = 0;
  double sign_changes_per_min = 0.0;
  double saturated_s = 0.0;     // s at the limit
  double saturated_share = 0.0;  // of the window, [0, 1]
  double max_abs = 0.0;          // rad
  double rms = 0.0;              // rad, time-weighted
};

struct ActuatorMetrics {
  int samples = 0;
  double duration_s = 0.0;  // t_last - t_first
  FinActivity rudder;
  FinActivity stern;
  double rpm_mean = 0.0;             // time-weighted
  double rpm_saturated_share = 0.0;  // of the window
};

// std::invalid_argument for a non-finite value, decreasing times or invalid
// limits (non-positive limits, negative deadband or tolerances). Fewer than
// two samples: a zero-length window (no rates, no shares).
ActuatorMetrics actuator_metrics(const std::vector<ActuatorSample>& samples, const ActuatorLimits& limits = {});

}  // namespace floe::report
