#include "floe/control/pid.hpp"

#include "floe/core/angles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::control {

Pid::Pid(const PidGains& gains, ErrorWrap wrap) : gains_(gains), wrap_(wrap) {
  const auto bad = [](double v) { return std::isnan(v) || v < 0.0; };
  if (bad(gains.kp) || bad(gains.ki) || bad(gains.kd))
    throw std::invalid_argument("Pid: gains must be >= 0 (the loop sign belongs to the caller)");
  if (std::isnan(gains.output_min) || std::isnan(gains.output_max) || gains.output_min > gains.output_max)
    throw std::invalid_argument("Pid: output_min must be <= output_max");
  if (bad(gains.integral_limit)) throw std::invalid_argument("Pid: integral_limit must be >= 0");
  if (bad(gains.derivative_filter_tau) || std::isinf(gains.derivative_filter_tau))
    throw std::invalid_argument("Pid: derivative_filter_tau must be finite and >= 0");
}

void Pid::reset(double integral) {
  integral_ = std::clamp(integral, -gains_.integral_limit, gains_.integral_limit);
  rate_filtered_ = 0.0;
  have_rate_ = false;
  have_measurement_ = false;
  terms_ = Terms{};
}

double Pid::update(double error, double measurement_rate, double dt, double feedforward) {
  const double e = wrap_ == ErrorWrap::angle ? floe::core::wrap_pi(error) : error;

  // The filter starts at the first sample so a non-zero initial rate does not
  // look like a step through the filter.
  if (!have_rate_) {
    rate_filtered_ = measurement_rate;
    have_rate_ = true;
  } else if (dt > 0.0) {
    rate_filtered_ += dt / (gains_.derivative_filter_tau + dt) * (measurement_rate - rate_filtered_);
  }

  const double p = gains_.kp * e;
  const double d = -gains_.kd * rate_filtered_;
  const double fixed = feedforward + p + d;

  if (dt > 0.0 && gains_.ki > 0.0) {
    const double step = gains_.ki * e * dt;
    const double candidate = std::clamp(integral_ + step, -gains_.integral_limit, gains_.integral_limit);
    const double v = fixed + candidate;
    const bool pushes_high = v > gains_.output_max && step > 0.0;
    const bool pushes_low = v < gains_.output_min && step < 0.0;
    if (!pushes_high && !pushes_low) integral_ = candidate;
  }

  terms_.feedforward = feedforward;
  terms_.proportional = p;
  terms_.integral = integral_;
  terms_.derivative = d;
  terms_.unsaturated = fixed + integral_;
  terms_.output = std::clamp(terms_.unsaturated, gains_.output_min, gains_.output_max);
  return terms_.output;
}

double Pid::update_from_measurement(double setpoint, double measurement, double dt, double feedforward) {
  double rate = 0.0;
  if (have_measurement_ && dt > 0.0) {
    double dy = measurement - last_measurement_;
    if (wrap_ == ErrorWrap::angle) dy = floe::core::wrap_pi(dy);
    rate = dy / dt;
  } else if (have_measurement_) {
    rate = rate_filtered_;  // repeated tick: keep the current rate estimate
  }
  if (dt > 0.0 || !have_measurement_) {
    last_measurement_ = measurement;
    have_measurement_ = true;
  }
  return update(setpoint - measurement, rate, dt, feedforward);
}

}  // namespace floe::control
