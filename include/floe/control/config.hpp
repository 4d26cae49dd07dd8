// Loaders for the `control` block of a run's YAML file:
//
//   control:
//     rate: 20                  # Hz: guidance + autopilot (their dt = 1 / rate)
//     state_max_age: 0.55       # s: an older vehicle state gets centred fins, a stopped propeller
//     guidance:  {approach_speed_max: 1.0, delta: 5.0, kappa_i: 0.003,
//                 integral_limit_deg: 5, integral_zone: 1.0, pitch_limit_deg: 15, min_horizontal_speed: 0.001}
//     autopilot: {speed:   {kp: .., ki: .., kd: .., integral_limit: .., derivative_filter_tau: ..},
//                 pitch:   {kp: .., ki: .., kd: .., integral_limit_deg: .., derivative_filter_tau: ..},
//                 heading: {...same keys as pitch...},
//                 fin_limit_deg: 15, rpm_max: 1525, speed_feedforward: 597.3,
//                 pitch_feedforward: 1.5934, feedforward_speed_min: 1.0}
//     reference: {source: scripted, scripted: {kind: line, start: [20, 20, 12], heading_deg: 45, speed: 2.0}}
//     failsafe:  {reference_max_age: 0.7, ice_max_age: 3, startup_grace: 30, handback_time: 10,
//                 speed: 1.5, loiter_radius: 40, ice_clearance: 5, ice_margin: 1, surface_margin: 1,
//                 floor_margin: 2, box_margin: 10, ridge_margin: 10, vertical_speed: 0.3,
//                 max_heading_error_deg: 6, turn_radius: 25, convergence_gain: 0.05, centre_spacing: 10}
//
// Every key is optional (the struct's default, i.e. the tuned value, stays);
// types and ranges are checked and unknown keys rejected (one line
// "FILE: key.path: expected ..., got ..." through floe::core::ConfigError).
// Scripted reference keys by kind (only the keys of the chosen kind are accepted):
//   all:       kind (line|turn|dive|lawnmower, default line), start_time (s), speed (m/s)
//   line:      start [x,y,z] (m), heading_deg
//   turn:      radius (m), direction (starboard|port), and either start + heading_deg,
//              or centre [x,y] (m) + depth (m) + start_bearing_deg
//   dive:      start, heading_deg, pitch_deg (+ up), depth_min, depth_max (m), yoyo (bool)
//   lawnmower: box_min [x,y], box_max [x,y] (m), spacing (m), legs (0 = all that fit),
//              along (north|east), depth (m)
#pragma once

#include "floe/control/autopilot.hpp"
#include "floe/control/failsafe.hpp"
#include "floe/control/guidance.hpp"
#include "floe/control/reference.hpp"
#include "floe/core/config.hpp"
#include "floe/core/input_age.hpp"

namespace floe::control {

enum class ReferenceSource {
  scripted,  // ScriptedReference from the `scripted` block
  planner,   // the planner's trajectory (delivered by the runtime); `scripted` is still validated if given
};

struct ReferenceConfig {
  ReferenceSource source = ReferenceSource::scripted;
  ScriptedReferenceSpec scripted;
};

// The whole `control:` block (floe-control), read by load_control_config
// alone. Each YAML key is the field's name.
struct ControlConfig {
  double rate = 20.0;  // Hz, > 0: guidance + autopilot; their time step is 1 / rate
  // s, [0.01, 3600]: a vehicle state older than this (or not finite) gets centred fins and a stopped
  // propeller; the default is floe::core::default_max_age of floe-sim's 20 Hz VEHICLE_STATE (0.55 s)
  double state_max_age = floe::core::default_max_age(20.0);
  GuidanceParams guidance;    // guidance: {...}
  AutopilotGains autopilot;   // autopilot: {...}
  ReferenceConfig reference;  // reference: {source, scripted}
  FailsafeConfig failsafe;    // failsafe: {...}; its startup_grace also covers the first vehicle state
};

// Each loader reads the keys of its own block and calls r.finish().
void load_guidance_params(floe::core::ConfigReader r, GuidanceParams& params);
void load_autopilot_gains(floe::core::ConfigReader r, AutopilotGains& gains);
void load_scripted_reference(floe::core::ConfigReader r, ScriptedReferenceSpec& spec);
void load_reference_config(floe::core::ConfigReader r, ReferenceConfig& config);
// The `failsafe` block (FailsafeConfig, include/floe/control/failsafe.hpp).
void load_failsafe_config(floe::core::ConfigReader r, FailsafeConfig& config);
// The whole `control` block (every key above, all optional); finishes it.
void load_control_config(floe::core::ConfigReader r, ControlConfig& config);

}  // namespace floe::control
