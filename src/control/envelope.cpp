#include "floe/control/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "floe/control/reference.hpp"

namespace floe::control {

namespace fv = floe::vehicle;
using floe::core::ActuatorCommand;
using floe::core::MotionState;

namespace {

struct Sample {
  double t = 0.0;
  MotionState state;
  GuidanceOutput desired;
  ActuatorCommand command;
  Reference reference;  // guidance experiments only
};

// `desired(t, state, dt, reference)` gives the autopilot's setpoints (and may
// fill the reference). The loop is floe-control's: setpoints and command from
// the state at t, command held to t + 1/rate.
template <class Desired>
std::vector<Sample> fly(const fv::Remus100& model, const fv::IntegratorOptions& integrator, const fv::VehicleState& x0,
                        const AutopilotGains& gains, double rate, double duration, Desired desired) {
  fv::VehicleIntegrator vehicle(model, integrator, x0, 0.0);
  Autopilot autopilot(gains);
  const double dt = 1.0 / rate;
  const long steps = std::lround(duration * rate);
  std::vector<Sample> log;
  log.reserve(static_cast<std::size_t>(steps));
  for (long k = 0; k < steps; ++k) {
    Sample s;
    s.t = static_cast<double>(k) * dt;
    s.state = vehicle.motion_state();
    const double step = k == 0 ? 0.0 : dt;
    s.desired = desired(s.t, s.state, step, s.reference);
    s.command = autopilot.update(s.state, s.desired, step);
    vehicle.set_command(s.command);
    vehicle.advance_to(static_cast<double>(k + 1) * dt);
    log.push_back(s);
  }
  return log;
}

fv::VehicleState start_state(const fv::Remus100& model, double speed, double depth) {
  return fv::straight_state(speed, fv::rpm_for_speed(model, speed), depth);
}

GuidanceOutput setpoint(double speed, double pitch, double heading) {
  GuidanceOutput d;
  d.speed = speed;
  d.pitch = pitch;
  d.heading = floe::core::wrap_pi(heading);
  return d;
}

// NED depth rate z' of a motion state.
double depth_rate(const MotionState& s) {
  const double phi = s.eta(3), theta = s.eta(4);
  return -s.nu(0) * std::sin(theta) + s.nu(1) * std::cos(theta) * std::sin(phi) +
         s.nu(2) * std::cos(theta) * std::cos(phi);
}

template <class F>
double mean_after(const std::vector<Sample>& log, double t0, F f) {
  double sum = 0.0;
  int n = 0;
  for (const Sample& s : log)
    if (s.t >= t0 - 1e-9) {
      sum += f(s);
      ++n;
    }
  return n > 0 ? sum / n : 0.0;
}

template <class F>
fv::FirstOrderFit fit_from(const std::vector<Sample>& log, double t_step, double y_final, F f) {
  std::vector<double> t, y;
  double y0 = 0.0;
  bool have_y0 = false;
  for (const Sample& s : log) {
    if (s.t < t_step - 1e-9) continue;
    if (!have_y0) {
      y0 = f(s);
      have_y0 = true;
    }
    t.push_back(s.t);
    y.push_back(f(s));
  }
  return fv::fit_first_order(t, y, t_step, y0, y_final);
}

double end_time(const std::vector<Sample>& log) { return log.empty() ? 0.0 : log.back().t; }

// Sign changes per minute of the stern command from t0 on: a sample's sign is
// +-1 beyond +-0.05 deg and none inside (the last sign is kept), as in
// floe::report::actuator_metrics.
double stern_sign_changes_per_min(const std::vector<Sample>& log, double t0) {
  const double eps = floe::core::deg_to_rad(0.05);
  int changes = 0, last_sign = 0;
  double first = -1.0, last = 0.0;
  for (const Sample& s : log) {
    if (s.t < t0) continue;
    const double ds = s.command.stern_rad;
    const int sign = ds > eps ? 1 : (ds < -eps ? -1 : 0);
    if (sign != 0) {
      if (last_sign != 0 && sign != last_sign) ++changes;
      last_sign = sign;
    }
    if (first < 0) first = s.t;
    last = s.t;
  }
  return last > first ? changes / ((last - first) / 60.0) : 0.0;
}

// Linear interpolation of y(x) at x on a grid sorted by x (clamped at the ends).
double crossing_speed(const std::vector<SpeedLimits>& grid, double margin, double theta) {
  std::vector<SpeedLimits> g = grid;
  std::sort(g.begin(), g.end(), [](const SpeedLimits& a, const SpeedLimits& b) { return a.speed < b.speed; });
  if (margin * g.front().max_pitch >= theta) return g.front().speed;
  for (std::size_t i = 1; i < g.size(); ++i) {
    const double a = margin * g[i - 1].max_pitch, b = margin * g[i].max_pitch;
    if (b >= theta) return g[i - 1].speed + (theta - a) / (b - a) * (g[i].speed - g[i - 1].speed);
  }
  return g.back().speed;  // never reached on the grid: the bound holds only at the planned speed
}

void validate(const fv::Remus100& model, const ClosedLoopOptions& o) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(o.rate)) throw std::invalid_argument("envelope: rate must be > 0");
  if (!(o.margin > 0.0 && o.margin <= 1.0)) throw std::invalid_argument("envelope: margin must be in (0, 1]");
  if (!(positive(o.planned_speed_lo) && o.planned_speed_lo <= o.planned_speed_hi && std::isfinite(o.planned_speed_hi)))
    throw std::invalid_argument("envelope: planned speeds must satisfy 0 < lo <= hi");
  if (o.speeds.empty()) throw std::invalid_argument("envelope: no speeds");
  const double reach = fv::speed_for_rpm(model, model.parameters().rpm_max);
  for (double s : o.speeds)
    if (!positive(s) || s >= reach)
      throw std::invalid_argument("envelope: speeds must be in (0, " + std::to_string(reach) + ") m/s");
  if (o.planned_speed_hi >= reach)
    throw std::invalid_argument("envelope: planned speed beyond the model's " + std::to_string(reach) + " m/s");
  if (!(o.pitch_probe > 0.0 && o.pitch_probe < floe::core::kPi / 2))
    throw std::invalid_argument("envelope: pitch_probe must be in (0, pi/2)");
  if (!positive(o.settle_s) || !positive(o.steady_s) || !(o.steady_window_s > 0.0 && o.steady_window_s < o.steady_s))
    throw std::invalid_argument("envelope: settle_s, steady_s > 0 and 0 < steady_window_s < steady_s");
}

// Theta ramp from -theta_b (after settle_s) to +theta_b at rate q, held 5 s.
std::vector<Sample> pitch_ramp(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                               const AutopilotGains& gains, double speed, double theta_b, double q,
                               const ClosedLoopOptions& o, double& ramp_end) {
  ramp_end = o.settle_s + 2.0 * theta_b / q;
  const double t0 = o.settle_s;
  return fly(model, integrator, start_state(model, speed, o.depth), gains, o.rate, ramp_end + 5.0,
             [&](double t, const MotionState&, double, Reference&) {
               const double theta = t < t0 ? -theta_b : std::min(theta_b, -theta_b + q * (t - t0));
               return setpoint(speed, theta, 0.0);
             });
}

double max_abs_stern(const std::vector<Sample>& log, double t0) {
  double m = 0.0;
  for (const Sample& s : log)
    if (s.t >= t0) m = std::max(m, std::abs(s.command.stern_rad));
  return m;
}

PitchRateResult pitch_rate(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                           const AutopilotGains& gains, double speed, double theta_b, const ClosedLoopOptions& o) {
  PitchRateResult r;
  r.speed = speed;
  r.pitch_bound = theta_b;
  const double saturated = gains.fin_limit - 1e-3;
  double ramp_end = 0.0;
  const auto unsaturated = [&](double q) {
    return max_abs_stern(pitch_ramp(model, integrator, gains, speed, theta_b, q, o, ramp_end), o.settle_s) < saturated;
  };
  double lo = floe::core::deg_to_rad(0.1), hi = floe::core::deg_to_rad(60.0);
  if (!unsaturated(lo)) {
    lo = 0.0;  // the fins saturate holding theta_b itself
  } else if (unsaturated(hi)) {
    lo = hi;
  } else {
    for (int i = 0; i < 10; ++i) {
      const double mid = 0.5 * (lo + hi);
      (unsaturated(mid) ? lo : hi) = mid;
    }
  }
  r.q_unsaturated = lo;
  r.q_test = o.margin * r.q_unsaturated;
  if (r.q_test <= 0.0) return r;
  const std::vector<Sample> log = pitch_ramp(model, integrator, gains, speed, theta_b, r.q_test, o, ramp_end);
  r.fit = fit_from(log, o.settle_s, r.q_test, [](const Sample& s) { return s.state.nu(4); });
  const double half = 0.5 * (o.settle_s + ramp_end);
  double sum = 0.0;
  int n = 0;
  for (const Sample& s : log)
    if (s.t >= half && s.t < ramp_end) {
      sum += s.desired.pitch - s.state.eta(4);
      ++n;
    }
  r.lag = n > 0 ? sum / n : 0.0;
  r.lag_s = r.lag / r.q_test;
  r.max_stern = max_abs_stern(log, o.settle_s);
  return r;
}

YoyoTracking yoyo_tracking(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                           const GuidanceParams& guidance_params, const AutopilotGains& gains, double speed,
                           double pitch, const ClosedLoopOptions& o) {
  YoyoTracking yt;
  yt.speed = speed;
  yt.pitch = pitch;
  yt.depth_rate = speed * std::sin(pitch);
  ScriptedReferenceSpec spec;
  spec.kind = ReferenceKind::dive;
  spec.yoyo = true;
  spec.speed = speed;
  spec.start = Eigen::Vector3d(0.0, 0.0, o.depth);
  spec.heading = 0.0;
  spec.pitch = -pitch;
  spec.depth_min = o.depth - 10.0;
  spec.depth_max = o.depth + 10.0;
  const ScriptedReference reference(spec);
  ConstantBearingGuidance guidance(guidance_params, 0.0);
  // Two full yo-yo periods after the settle time.
  const double period = 2.0 * (spec.depth_max - spec.depth_min) / yt.depth_rate;
  const std::vector<Sample> log =
      fly(model, integrator, start_state(model, speed, o.depth), gains, o.rate, o.settle_s + 2.0 * period,
          [&](double t, const MotionState& s, double dt, Reference& ref) {
            ref = reference.at(t);
            return guidance.update(s.eta.head<3>(), ref.position, ref.velocity, dt);
          });
  yt.fit = fit_from(log, 0.0, yt.depth_rate, [](const Sample& s) { return depth_rate(s.state); });
  double sum2 = 0.0;
  int n = 0;
  for (const Sample& s : log) {
    if (s.t < o.settle_s) continue;
    const Eigen::Vector3d e = s.state.eta.head<3>() - s.reference.position;
    sum2 += e.squaredNorm();
    yt.max_error = std::max(yt.max_error, e.norm());
    yt.max_stern = std::max(yt.max_stern, std::abs(s.command.stern_rad));
    ++n;
  }
  if (n > 0) yt.rms_error = std::sqrt(sum2 / n);
  yt.stern_sign_changes_per_min = stern_sign_changes_per_min(log, o.settle_s);
  return yt;
}

}  // namespace

TurnTracking turn_tracking(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                           const GuidanceParams& guidance_params, const AutopilotGains& gains, double speed,
                           double yaw_rate, const ClosedLoopOptions& o) {
  TurnTracking tt;
  tt.speed = speed;
  tt.yaw_rate = yaw_rate;
  tt.radius = speed / yaw_rate;
  const double t_line = o.settle_s, radius = tt.radius, depth = o.depth;
  const Eigen::Vector2d centre(speed * t_line, radius);
  // Straight north from the origin, then a starboard circle about `centre`.
  const auto reference = [=](double t) {
    Reference ref;
    if (t < t_line) {
      ref.position << speed * t, 0.0, depth;
      ref.velocity << speed, 0.0, 0.0;
    } else {
      const double a = speed * (t - t_line) / radius;
      ref.position << centre.x() + radius * std::sin(a), centre.y() - radius * std::cos(a), depth;
      ref.velocity << speed * std::cos(a), speed * std::sin(a), 0.0;
    }
    return ref;
  };
  ConstantBearingGuidance guidance(guidance_params, 0.0);
  const std::vector<Sample> log =
      fly(model, integrator, start_state(model, speed, depth), gains, o.rate, t_line + o.steady_s,
          [&](double t, const MotionState& s, double dt, Reference& ref) {
            ref = reference(t);
            return guidance.update(s.eta.head<3>(), ref.position, ref.velocity, dt);
          });
  const double t_end = end_time(log);
  const double steady_r = mean_after(log, t_end - o.steady_window_s, [](const Sample& s) { return s.state.nu(5); });
  tt.fit = fit_from(log, t_line, steady_r, [](const Sample& s) { return s.state.nu(5); });
  const double t_steady = t_line + 0.5 * o.steady_s;
  double sum2 = 0.0, along = 0.0, cross = 0.0;
  int n = 0, saturated = 0, in_turn = 0;
  for (const Sample& s : log) {
    if (s.t < t_line) continue;
    ++in_turn;
    tt.max_rudder = std::max(tt.max_rudder, std::abs(s.command.rudder_rad));
    if (std::abs(s.command.rudder_rad) >= gains.fin_limit - 1e-3) ++saturated;
    if (s.t < t_steady) continue;
    const Eigen::Vector3d e = s.state.eta.head<3>() - s.reference.position;
    const Eigen::Vector2d tangent = s.reference.velocity.head<2>().normalized();
    const Eigen::Vector2d outward = (s.reference.position.head<2>() - centre).normalized();
    sum2 += e.squaredNorm();
    tt.max_error = std::max(tt.max_error, e.norm());
    along += -e.head<2>().dot(tangent);
    cross += e.head<2>().dot(outward);
    ++n;
  }
  if (n > 0) {
    tt.rms_error = std::sqrt(sum2 / n);
    tt.along_lag = along / n;
    tt.cross_offset = cross / n;
  }
  tt.lag_s = tt.along_lag / speed;
  tt.stern_sign_changes_per_min = stern_sign_changes_per_min(log, t_line);
  tt.rudder_saturated = in_turn > 0 ? static_cast<double>(saturated) / in_turn : 0.0;
  return tt;
}

SpeedLimits speed_limits(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                         const AutopilotGains& gains, double speed,
                         const ClosedLoopOptions& o) {
  SpeedLimits p;
  p.speed = speed;
  const fv::VehicleState x0 = start_state(model, speed, o.depth);
  p.max_yaw_rate = std::numeric_limits<double>::infinity();
  for (double sign : {1.0, -1.0}) {
    const auto log = fly(model, integrator, x0, gains, o.rate, o.steady_s,
                         [&](double, const MotionState& s, double, Reference&) {
                           return setpoint(speed, 0.0, s.eta(5) + sign * floe::core::kPi / 2);
                         });
    const double t0 = end_time(log) - o.steady_window_s;
    const double r = std::abs(mean_after(log, t0, [](const Sample& s) { return s.state.nu(5); }));
    if (r < p.max_yaw_rate) {
      p.max_yaw_rate = r;
      p.turn_speed = mean_after(log, t0, [](const Sample& s) { return s.state.nu.head<3>().norm(); });
      p.turn_rpm = mean_after(log, t0, [](const Sample& s) { return s.command.rpm; });
    }
  }
  p.min_radius = p.turn_speed / p.max_yaw_rate;
  p.max_pitch = std::numeric_limits<double>::infinity();
  for (double sign : {1.0, -1.0}) {
    const auto log = fly(model, integrator, x0, gains, o.rate, o.steady_s,
                         [&](double, const MotionState&, double, Reference&) {
                           return setpoint(speed, sign * o.pitch_probe, 0.0);
                         });
    const double t0 = end_time(log) - o.steady_window_s;
    const double theta = std::abs(mean_after(log, t0, [](const Sample& s) { return s.state.eta(4); }));
    if (theta < p.max_pitch) {
      p.max_pitch = theta;
      p.pitch_fin_limited = std::abs(log.back().command.stern_rad) >= gains.fin_limit - 1e-3;
    }
  }
  return p;
}

ClosedLoopEnvelope closed_loop_envelope(const fv::Remus100& model, const fv::IntegratorOptions& integrator,
                                        const GuidanceParams& guidance, const AutopilotGains& gains,
                                        const ClosedLoopOptions& o) {
  validate(model, o);
  // Construct once so inconsistent gains fail before any simulation.
  Autopilot check_gains(gains);
  ConstantBearingGuidance check_guidance(guidance);
  ClosedLoopEnvelope env;
  for (double s : o.speeds) env.speeds.push_back(speed_limits(model, integrator, gains, s, o));
  const double u = o.planned_speed_lo;
  env.planned = speed_limits(model, integrator, gains, u, o);

  PlannerBounds& b = env.bounds;
  b.margin = o.margin;
  b.r = o.margin * env.planned.max_yaw_rate;
  const double theta_fins = o.margin * env.planned.max_pitch;
  b.theta_from_guidance = guidance.pitch_limit <= theta_fins;
  b.theta = std::min(guidance.pitch_limit, theta_fins);
  env.pitch_rate = pitch_rate(model, integrator, gains, u, b.theta, o);
  b.q = o.margin * env.pitch_rate.q_unsaturated;
  std::vector<SpeedLimits> grid = env.speeds;
  grid.push_back(env.planned);
  b.u_min = crossing_speed(grid, o.margin, b.theta);
  b.u_max = fv::speed_for_rpm(model, o.margin * std::min(gains.rpm_max, model.parameters().rpm_max));
  env.turn = turn_tracking(model, integrator, guidance, gains, u, b.r, o);
  env.yoyo = yoyo_tracking(model, integrator, guidance, gains, u, b.theta, o);
  return env;
}

}  // namespace floe::control
