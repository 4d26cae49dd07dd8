// Open-loop maneuvering envelope of the REMUS-100 model: what the vehicle
// does with fixed actuator commands, flown through the same CVODE integration
// as `floe vehicle replay` (every run here IS a replay() of a command table,
// which step_inputs() returns so anyone can re-fly it).
//
// Each point starts in straight, level flight at the requested speed (surge
// equilibrium rpm from rpm_for_speed(), state u = speed, actuators at that
// rpm), flies straight for `straight_s`, steps one fin and holds it for
// `response_s`. Steady values are means over the last `steady_window_s`;
// time constants are first-order fits of the response to the fin step
// (fit_first_order). The vehicle flies in still water (the model's current is
// not used): the envelope is a property of the vehicle relative to the water.
#pragma once

#include <vector>

#include "floe/core/angles.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"
#include "floe/vehicle/replay.hpp"

namespace floe::vehicle {

// First order plus dead time, y(t) = y0 + (y_final - y0)(1 - exp(-(t - t_step - dead_time)/time_constant)),
// fitted by least squares of ln(1 - s) against t, s = (y - y0)/(y_final - y0),
// over the samples with 0.1 <= s <= 0.9 up to the first one that reaches 0.9
// (an overshooting or slowly drifting tail does not bend the fit).
// valid = false (NaN fields) with fewer than 3 such samples or y_final == y0.
struct FirstOrderFit {
  bool valid = false;
  double time_constant = 0.0;  // s
  double dead_time = 0.0;      // s after the step (fin lag, transport), may be slightly negative
  double rise_63 = 0.0;        // s from the step to s >= 1 - 1/e (first sample), NaN if never
  int samples = 0;             // samples used in the fit
};
FirstOrderFit fit_first_order(const std::vector<double>& t, const std::vector<double>& y, double t_step, double y0,
                              double y_final);

// Propeller command that holds the straight, level vehicle (fins 0, no
// sway/heave/rotation) in surge equilibrium at `speed` (m/s): the root of
// u'(u = speed, n) = 0 by bisection on [0, rpm_max]. std::invalid_argument
// when speed <= 0 or not reachable at rpm_max.
double rpm_for_speed(const Remus100& model, double speed);

// Steady straight-flight speed at propeller command rpm (> 0): the root of
// u'(u, rpm) = 0 by bisection (the inverse of rpm_for_speed).
double speed_for_rpm(const Remus100& model, double rpm);

// Straight, level, heading north at depth `depth`, u = speed, propeller state
// at rpm (fins 0).
VehicleState straight_state(double speed, double rpm, double depth = 50.0);

struct OpenLoopOptions {
  std::vector<double> speeds{1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5};  // m/s (straight flight)
  std::vector<double> rudders{floe::core::deg_to_rad(5.0), floe::core::deg_to_rad(10.0),
                              floe::core::deg_to_rad(15.0)};  // rad; 15 deg is full rudder
  std::vector<double> sterns{floe::core::deg_to_rad(2.5), floe::core::deg_to_rad(5.0)};  // rad; each flown + (dive) and - (climb)
  double straight_s = 30.0;      // s of straight flight before the fin step
  double response_s = 40.0;      // s the fin is held
  double sample_s = 0.05;        // s between output samples
  double steady_window_s = 5.0;  // s at the end averaged for steady values
  double depth = 50.0;           // m (the model has no surface; any depth gives the same answer)
};

struct TurnPoint {
  double rpm = 0.0;             // propeller command (rpm)
  double rudder = 0.0;          // rudder command (rad, > 0 starboard)
  double straight_speed = 0.0;  // U just before the rudder step (m/s)
  double speed = 0.0;           // steady U = |(u, v, w)| in the turn (m/s)
  double yaw_rate = 0.0;        // steady r (rad/s)
  double radius = 0.0;          // U / |r| (m)
  double sway = 0.0;            // steady v (m/s)
  double roll = 0.0;            // steady phi (rad)
  FirstOrderFit yaw_rate_fit;   // r after the rudder step
};

struct PitchPoint {
  double rpm = 0.0;
  double stern = 0.0;           // stern command (rad, > 0 nose down)
  double straight_speed = 0.0;  // m/s
  double speed = 0.0;           // steady U (m/s)
  double pitch = 0.0;           // steady theta (rad)
  double depth_rate = 0.0;      // steady z' (m/s, > 0 diving)
  FirstOrderFit pitch_fit;      // theta after the stern step (the open-loop pitch is 2nd order, zeta ~0.8)
};

struct OpenLoopEnvelope {
  std::vector<TurnPoint> turns;   // speeds x rudders
  std::vector<PitchPoint> pitch;  // speeds x (+-sterns)
};

// The command table of one open-loop point: rows every sample_s from 0 to
// straight_s + response_s; fins 0 before straight_s, `rudder` / `stern` from it.
std::vector<InputRow> step_inputs(double rpm, double rudder, double stern, const OpenLoopOptions& options);

TurnPoint steady_turn(const Remus100& model, const IntegratorOptions& integrator, double speed, double rudder,
                      const OpenLoopOptions& options);
PitchPoint steady_pitch(const Remus100& model, const IntegratorOptions& integrator, double speed, double stern,
                        const OpenLoopOptions& options);

// Every speed x rudder turn and speed x (+-stern) pitch point. std::invalid_argument
// for empty or non-positive grids, non-positive durations or a sample step
// that does not fit the window.
OpenLoopEnvelope open_loop_envelope(const Remus100& model, const IntegratorOptions& integrator,
                                    const OpenLoopOptions& options);

}  // namespace floe::vehicle
