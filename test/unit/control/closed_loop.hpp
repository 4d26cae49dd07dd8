// In-process closed loop: scripted reference → CB guidance → autopilot →
// REMUS-100 (CVODE), all at one rate with a zero-order hold on the commands,
// the way floe-control and floe-sim run in lockstep. Shared by the closed-loop
// tests and the gain-tuning program (test/bench/control/control_tune.cpp).
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "floe/control/autopilot.hpp"
#include "floe/control/guidance.hpp"
#include "floe/control/reference.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"

namespace floe::control::testing {

struct ClosedLoopSetup {
  ScriptedReferenceSpec reference;
  GuidanceParams guidance;
  AutopilotGains autopilot;
  Eigen::Vector3d start{20.0, 20.0, 12.0};        // initial NED position (m)
  double heading = floe::core::deg_to_rad(45.0);  // initial ψ (rad)
  double initial_speed = 0.0;                     // initial u (m/s); the propeller starts at the matching rpm
  double duration = 300.0;                        // s
  double rate = 20.0;                             // Hz, control and ZOH rate
};

struct ClosedLoopSample {
  double t = 0.0;  // s
  floe::core::MotionState state;
  Reference reference;
  GuidanceOutput guidance;
  floe::core::ActuatorCommand command;  // held over [t, t + 1/rate)
};

// Any reference source: ref(t, state) is asked once per control step with the
// vehicle's state at t. The guidance's held heading starts at x0's heading.
using ReferenceSource = std::function<Reference(double t, const floe::core::MotionState& state)>;

inline std::vector<ClosedLoopSample> run_reference_loop(const floe::vehicle::VehicleState& x0,
                                                        const ReferenceSource& reference, double duration,
                                                        double rate, const GuidanceParams& guidance_params = {},
                                                        const AutopilotGains& gains = {}) {
  const floe::vehicle::Remus100 model;
  floe::vehicle::IntegratorOptions options;
  options.rtol = 1e-7;
  options.atol = 1e-7;
  floe::vehicle::VehicleIntegrator vehicle(model, options, x0, 0.0);

  ConstantBearingGuidance guidance(guidance_params, x0(floe::vehicle::kPsi));
  Autopilot autopilot(gains);

  const double dt = 1.0 / rate;
  const long steps = std::lround(duration * rate);
  std::vector<ClosedLoopSample> log;
  log.reserve(static_cast<std::size_t>(steps));
  for (long k = 0; k < steps; ++k) {
    ClosedLoopSample s;
    s.t = static_cast<double>(k) * dt;
    s.state = vehicle.motion_state();
    s.reference = reference(s.t, s.state);
    const double step = k == 0 ? 0.0 : dt;
    s.guidance = guidance.update(s.state.eta.head<3>(), s.reference.position, s.reference.velocity, step);
    s.command = autopilot.update(s.state, s.guidance, step);
    vehicle.set_command(s.command);
    vehicle.advance_to(static_cast<double>(k + 1) * dt);
    log.push_back(s);
  }
  return log;
}

inline std::vector<ClosedLoopSample> run_closed_loop(const ClosedLoopSetup& setup) {
  using floe::vehicle::VehicleState;
  VehicleState x0 = VehicleState::Zero();
  x0.head<3>() = setup.start;
  x0(floe::vehicle::kPsi) = setup.heading;
  x0(floe::vehicle::kU) = setup.initial_speed;
  x0(floe::vehicle::kRpm) = setup.initial_speed * setup.autopilot.speed_feedforward;
  const ScriptedReference reference(setup.reference);
  return run_reference_loop(
      x0, [&reference](double t, const floe::core::MotionState&) { return reference.at(t); }, setup.duration,
      setup.rate, setup.guidance, setup.autopilot);
}

struct ClosedLoopMetrics {
  double rms_position_error = 0.0;  // 3-D, m, over t >= settle
  double max_position_error = 0.0;  // m, over t >= settle
  double rms_depth_error = 0.0;     // m, over t >= settle
  double max_depth_error = 0.0;     // m
  double rms_pitch_error = 0.0;     // θ − θ_d, rad
  double max_fin = 0.0;             // largest |δ_r,c|, |δ_s,c| over t >= settle (rad)
  double stern_sign_changes_per_min = 0.0;  // sign changes of δ_s,c (|δ| > 0.05° both sides)
  double stern_reversals_per_min = 0.0;     // direction reversals of δ_s,c (steps > 0.05°)
  double rudder_reversals_per_min = 0.0;
};

inline ClosedLoopMetrics evaluate(const std::vector<ClosedLoopSample>& log, double settle) {
  ClosedLoopMetrics m;
  const double eps = floe::core::deg_to_rad(0.05);
  double sum_p = 0, sum_z = 0, sum_th = 0, first_t = -1, last_t = 0;
  int n = 0, sign_changes = 0, stern_rev = 0, rudder_rev = 0;
  int last_sign = 0, last_stern_dir = 0, last_rudder_dir = 0;
  double last_stern = 0, last_rudder = 0;
  for (const ClosedLoopSample& s : log) {
    if (s.t < settle) continue;
    const Eigen::Vector3d e = s.state.eta.head<3>() - s.reference.position;
    sum_p += e.squaredNorm();
    sum_z += e.z() * e.z();
    const double eth = s.state.eta(4) - s.guidance.pitch;
    sum_th += eth * eth;
    m.max_position_error = std::max(m.max_position_error, e.norm());
    m.max_depth_error = std::max(m.max_depth_error, std::abs(e.z()));
    m.max_fin = std::max({m.max_fin, std::abs(s.command.stern_rad), std::abs(s.command.rudder_rad)});
    const double ds = s.command.stern_rad;
    const int sign = ds > eps ? 1 : (ds < -eps ? -1 : 0);
    if (sign != 0) {
      if (last_sign != 0 && sign != last_sign) ++sign_changes;
      last_sign = sign;
    }
    if (n > 0) {
      const auto reversal = [eps](double now, double& last, int& last_dir, int& count) {
        const double d = now - last;
        if (std::abs(d) < eps) return;  // too small a step to call a direction
        const int dir = d > 0 ? 1 : -1;
        if (last_dir != 0 && dir != last_dir) ++count;
        last_dir = dir;
        last = now;
      };
      reversal(ds, last_stern, last_stern_dir, stern_rev);
      reversal(s.command.rudder_rad, last_rudder, last_rudder_dir, rudder_rev);
    } else {
      last_stern = ds;
      last_rudder = s.command.rudder_rad;
      first_t = s.t;
    }
    last_t = s.t;
    ++n;
  }
  if (n == 0) return m;
  m.rms_position_error = std::sqrt(sum_p / n);
  m.rms_depth_error = std::sqrt(sum_z / n);
  m.rms_pitch_error = std::sqrt(sum_th / n);
  const double minutes = std::max(last_t - first_t, 1e-9) / 60.0;
  m.stern_sign_changes_per_min = sign_changes / minutes;
  m.stern_reversals_per_min = stern_rev / minutes;
  m.rudder_reversals_per_min = rudder_rev / minutes;
  return m;
}

}  // namespace floe::control::testing
