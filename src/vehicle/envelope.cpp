#include "floe/vehicle/envelope.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace floe::vehicle {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void validate(const OpenLoopOptions& o) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (o.speeds.empty()) throw std::invalid_argument("envelope: no speeds");
  for (double s : o.speeds)
    if (!positive(s)) throw std::invalid_argument("envelope: speeds must be > 0");
  for (double d : o.rudders)
    if (!positive(d)) throw std::invalid_argument("envelope: rudder angles must be > 0");
  for (double d : o.sterns)
    if (!positive(d)) throw std::invalid_argument("envelope: stern angles must be > 0");
  if (!positive(o.straight_s) || !positive(o.response_s) || !positive(o.sample_s) || !positive(o.steady_window_s))
    throw std::invalid_argument("envelope: durations and the sample step must be > 0");
  if (o.steady_window_s >= o.response_s || o.sample_s * 10 > o.response_s)
    throw std::invalid_argument("envelope: the steady window and sample step must fit the response time");
}

// Flies step_inputs() through replay(); `first` is the index of the first
// sample at or after the fin step.
struct StepRun {
  std::vector<ReplayRow> rows;
  std::size_t first = 0;
  std::size_t steady_from = 0;  // first sample of the steady window
};

StepRun fly_step(const Remus100& model, const IntegratorOptions& integrator, double speed, double rudder, double stern,
                 const OpenLoopOptions& o) {
  validate(o);
  const double rpm = rpm_for_speed(model, speed);
  StepRun run;
  run.rows = replay(model, integrator, straight_state(speed, rpm, o.depth), step_inputs(rpm, rudder, stern, o));
  const double t_end = run.rows.back().t;
  while (run.first < run.rows.size() && run.rows[run.first].t < o.straight_s - 1e-9) ++run.first;
  run.steady_from = run.first;
  while (run.steady_from < run.rows.size() && run.rows[run.steady_from].t < t_end - o.steady_window_s - 1e-9)
    ++run.steady_from;
  return run;
}

double steady_mean(const StepRun& run, int index) {
  double sum = 0.0;
  for (std::size_t i = run.steady_from; i < run.rows.size(); ++i) sum += run.rows[i].state[index];
  return sum / static_cast<double>(run.rows.size() - run.steady_from);
}

double steady_speed(const StepRun& run) {
  double sum = 0.0;
  for (std::size_t i = run.steady_from; i < run.rows.size(); ++i) sum += run.rows[i].state.segment<3>(kU).norm();
  return sum / static_cast<double>(run.rows.size() - run.steady_from);
}

FirstOrderFit fit_after_step(const StepRun& run, int index, double t_step, double y_final) {
  std::vector<double> t, y;
  for (std::size_t i = run.first; i < run.rows.size(); ++i) {
    t.push_back(run.rows[i].t);
    y.push_back(run.rows[i].state[index]);
  }
  return fit_first_order(t, y, t_step, run.rows[run.first].state[index], y_final);
}

}  // namespace

FirstOrderFit fit_first_order(const std::vector<double>& t, const std::vector<double>& y, double t_step, double y0,
                              double y_final) {
  FirstOrderFit fit;
  fit.time_constant = fit.dead_time = fit.rise_63 = kNaN;
  const double span = y_final - y0;
  if (t.size() != y.size() || !(std::abs(span) > 0.0) || !std::isfinite(span)) return fit;
  double n = 0, st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_step) continue;
    const double s = (y[i] - y0) / span;
    if (std::isnan(fit.rise_63) && s >= 1.0 - std::exp(-1.0)) fit.rise_63 = t[i] - t_step;
    if (s >= 0.9) break;
    if (s < 0.1) continue;
    const double l = std::log(1.0 - s);
    n += 1;
    st += t[i];
    sl += l;
    stt += t[i] * t[i];
    stl += t[i] * l;
  }
  fit.samples = static_cast<int>(n);
  const double det = n * stt - st * st;
  if (n < 3 || !(det > 0.0)) return fit;
  const double slope = (n * stl - st * sl) / det;  // -1/tau
  const double intercept = (sl - slope * st) / n;   // (t_step + dead_time)/tau
  if (!(slope < 0.0)) return fit;
  fit.time_constant = -1.0 / slope;
  fit.dead_time = intercept * fit.time_constant - t_step;
  fit.valid = true;
  return fit;
}

double rpm_for_speed(const Remus100& model, double speed) {
  if (!(std::isfinite(speed) && speed > 0.0))
    throw std::invalid_argument("rpm_for_speed: speed must be > 0, got " + std::to_string(speed));
  const auto accel = [&](double rpm) {
    VehicleState x = straight_state(speed, rpm);
    return model.derivative(x, {0.0, 0.0, rpm})[kU];
  };
  double lo = 0.0, hi = model.parameters().rpm_max;
  if (!(accel(hi) >= 0.0))
    throw std::invalid_argument("rpm_for_speed: " + std::to_string(speed) + " m/s is beyond the speed at " +
                                std::to_string(hi) + " rpm");
  for (int i = 0; i < 60 && hi - lo > 1e-9; ++i) {
    const double mid = 0.5 * (lo + hi);
    (accel(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double speed_for_rpm(const Remus100& model, double rpm) {
  if (!(std::isfinite(rpm) && rpm > 0.0 && rpm <= model.parameters().rpm_max))
    throw std::invalid_argument("speed_for_rpm: rpm must be in (0, rpm_max], got " + std::to_string(rpm));
  const auto accel = [&](double speed) { return model.derivative(straight_state(speed, rpm), {0.0, 0.0, rpm})[kU]; };
  double lo = 0.0, hi = 10.0;  // the thrust at rpm_max balances the drag near 2.55 m/s
  for (int i = 0; i < 80 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (accel(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

VehicleState straight_state(double speed, double rpm, double depth) {
  VehicleState x = VehicleState::Zero();
  x[kZ] = depth;
  x[kU] = speed;
  x[kRpm] = rpm;
  return x;
}

std::vector<InputRow> step_inputs(double rpm, double rudder, double stern, const OpenLoopOptions& o) {
  validate(o);
  const long n_straight = std::lround(o.straight_s / o.sample_s);
  const long n_total = n_straight + std::lround(o.response_s / o.sample_s);
  std::vector<InputRow> rows;
  rows.reserve(static_cast<std::size_t>(n_total + 1));
  for (long k = 0; k <= n_total; ++k) {
    const bool stepped = k >= n_straight;
    rows.push_back({static_cast<double>(k) * o.sample_s, stepped ? rudder : 0.0, stepped ? stern : 0.0, rpm});
  }
  return rows;
}

TurnPoint steady_turn(const Remus100& model, const IntegratorOptions& integrator, double speed, double rudder,
                      const OpenLoopOptions& o) {
  const StepRun run = fly_step(model, integrator, speed, rudder, 0.0, o);
  TurnPoint p;
  p.rpm = run.rows.back().state[kRpm];
  p.rudder = rudder;
  p.straight_speed = run.rows[run.first].state.segment<3>(kU).norm();
  p.speed = steady_speed(run);
  p.yaw_rate = steady_mean(run, kR);
  p.radius = p.speed / std::abs(p.yaw_rate);
  p.sway = steady_mean(run, kV);
  p.roll = steady_mean(run, kPhi);
  p.yaw_rate_fit = fit_after_step(run, kR, o.straight_s, p.yaw_rate);
  return p;
}

PitchPoint steady_pitch(const Remus100& model, const IntegratorOptions& integrator, double speed, double stern,
                        const OpenLoopOptions& o) {
  const StepRun run = fly_step(model, integrator, speed, 0.0, stern, o);
  PitchPoint p;
  p.rpm = run.rows.back().state[kRpm];
  p.stern = stern;
  p.straight_speed = run.rows[run.first].state.segment<3>(kU).norm();
  p.speed = steady_speed(run);
  p.pitch = steady_mean(run, kTheta);
  const ReplayRow& a = run.rows[run.steady_from];
  const ReplayRow& b = run.rows.back();
  p.depth_rate = (b.state[kZ] - a.state[kZ]) / (b.t - a.t);
  p.pitch_fit = fit_after_step(run, kTheta, o.straight_s, p.pitch);
  return p;
}

OpenLoopEnvelope open_loop_envelope(const Remus100& model, const IntegratorOptions& integrator,
                                    const OpenLoopOptions& o) {
  validate(o);
  OpenLoopEnvelope env;
  for (double speed : o.speeds) {
    for (double rudder : o.rudders) env.turns.push_back(steady_turn(model, integrator, speed, rudder, o));
    for (double stern : o.sterns)
      for (double sign : {1.0, -1.0}) env.pitch.push_back(steady_pitch(model, integrator, speed, sign * stern, o));
  }
  return env;
}

}  // namespace floe::vehicle
