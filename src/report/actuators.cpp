#include "floe/report/actuators.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace floe::report {

namespace {

// Accumulates one fin's series sample by sample.
class FinCounter {
 public:
  FinCounter(double limit, double deadband, double tolerance) : limit_(limit), deadband_(deadband), tolerance_(tolerance) {}

  // delta held for dt seconds (dt = 0 for the last sample).
  void add(double delta, double dt) {
    const int sign = delta > deadband_ ? 1 : (delta < -deadband_ ? -1 : 0);
    if (sign != 0) {
      if (last_sign_ != 0 && sign != last_sign_) ++out_.sign_changes;
      last_sign_ = sign;
    }
    if (std::abs(delta) >= limit_ - tolerance_) out_.saturated_s += dt;
    out_.max_abs = std::max(out_.max_abs, std::abs(delta));
    sum_sq_ += delta * delta * dt;
  }

  FinActivity finish(double duration) {
    if (duration > 0.0) {
      out_.sign_changes_per_min = out_.sign_changes / (duration / 60.0);
      out_.saturated_share = out_.saturated_s / duration;
      out_.rms = std::sqrt(sum_sq_ / duration);
    }
    return out_;
  }

 private:
  double limit_, deadband_, tolerance_;
  int last_sign_ = 0;
  double sum_sq_ = 0.0;
  FinActivity out_;
};

}  // namespace

ActuatorMetrics actuator_metrics(const std::vector<ActuatorSample>& samples, const ActuatorLimits& limits) {
  if (!(limits.rudder_max > 0.0 && limits.stern_max > 0.0 && limits.rpm_max > 0.0 && limits.deadband >= 0.0 &&
        limits.fin_saturation_tolerance >= 0.0 && limits.rpm_saturation_tolerance >= 0.0))
    throw std::invalid_argument("actuator_metrics: limits must be > 0, deadband and tolerances >= 0");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ActuatorSample& s = samples[i];
    if (!(std::isfinite(s.t) && std::isfinite(s.rudder_rad) && std::isfinite(s.stern_rad) && std::isfinite(s.rpm)))
      throw std::invalid_argument("actuator_metrics: sample " + std::to_string(i) + " is not finite");
    if (i > 0 && s.t < samples[i - 1].t)
      throw std::invalid_argument("actuator_metrics: sample " + std::to_string(i) + ": time decreases");
  }
  ActuatorMetrics m;
  m.samples = static_cast<int>(samples.size());
  FinCounter rudder(limits.rudder_max, limits.deadband, limits.fin_saturation_tolerance);
  FinCounter stern(limits.stern_max, limits.deadband, limits.fin_saturation_tolerance);
  double rpm_sum = 0.0, rpm_saturated = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ActuatorSample& s = samples[i];
    const double dt = i + 1 < samples.size() ? samples[i + 1].t - s.t : 0.0;
    rudder.add(s.rudder_rad, dt);
    stern.add(s.stern_rad, dt);
    rpm_sum += s.rpm * dt;
    if (s.rpm >= limits.rpm_max - limits.rpm_saturation_tolerance) rpm_saturated += dt;
  }
  m.duration_s = samples.size() > 1 ? samples.back().t - samples.front().t : 0.0;
  m.rudder = rudder.finish(m.duration_s);
  m.stern = stern.finish(m.duration_s);
  if (m.duration_s > 0.0) {
    m.rpm_mean = rpm_sum / m.duration_s;
    m.rpm_saturated_share = rpm_saturated / m.duration_s;
  }
  return m;
}

}  // namespace floe::report
