#include "floe/control/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::control {

ConstantBearingGuidance::ConstantBearingGuidance(const GuidanceParams& params, double initial_heading_rad)
    : params_(params) {
  if (!(params.approach_speed_max > 0.0)) throw std::invalid_argument("guidance: approach_speed_max must be > 0");
  if (!(params.delta > 0.0)) throw std::invalid_argument("guidance: delta must be > 0");
  if (!(params.kappa_i >= 0.0)) throw std::invalid_argument("guidance: kappa_i must be >= 0");
  if (!(params.integral_limit >= 0.0)) throw std::invalid_argument("guidance: integral_limit must be >= 0");
  if (!(params.integral_zone > 0.0)) throw std::invalid_argument("guidance: integral_zone must be > 0");
  if (!(params.pitch_limit > 0.0 && params.pitch_limit < floe::core::kPi / 2))
    throw std::invalid_argument("guidance: pitch_limit must be in (0, pi/2)");
  if (!(params.min_horizontal_speed > 0.0))
    throw std::invalid_argument("guidance: min_horizontal_speed must be > 0");
  reset(initial_heading_rad);
}

void ConstantBearingGuidance::reset(double initial_heading_rad) {
  integral_ = 0.0;
  heading_ = floe::core::wrap_pi(initial_heading_rad);
}

GuidanceOutput ConstantBearingGuidance::update(const Eigen::Vector3d& p, const Eigen::Vector3d& p_ref,
                                               const Eigen::Vector3d& v_ref, double dt_s) {
  if (!(dt_s >= 0.0)) throw std::invalid_argument("guidance: dt must be >= 0");
  GuidanceOutput out;
  out.position_error = p - p_ref;
  const Eigen::Vector3d& e = out.position_error;
  // Eq. (8): the approach velocity saturates smoothly at U_a,max for |p̃| ≫ Δ.
  out.v_desired = v_ref - params_.approach_speed_max * e / std::sqrt(e.squaredNorm() + params_.delta * params_.delta);
  const Eigen::Vector3d& v = out.v_desired;
  out.speed = v.norm();

  const double horizontal = std::hypot(v.x(), v.y());
  out.heading_held = horizontal < params_.min_horizontal_speed;
  if (!out.heading_held) heading_ = std::atan2(v.y(), v.x());
  out.heading = heading_;

  const double limit = params_.pitch_limit;
  const double geometric = -std::atan2(v.z(), horizontal);  // horizontal >= 0: equals −atan(v_z/h)
  if (dt_s > 0.0 && params_.kappa_i > 0.0 && std::abs(e.z()) <= params_.integral_zone) {
    const double step = params_.kappa_i * e.z() * dt_s;
    const double candidate = std::clamp(integral_ + step, -params_.integral_limit, params_.integral_limit);
    const double raw = geometric + candidate;
    const bool pushes_past_limit = (raw > limit && step > 0.0) || (raw < -limit && step < 0.0);
    if (!pushes_past_limit) integral_ = candidate;
  }
  out.pitch_integral = integral_;
  out.pitch = std::clamp(geometric + integral_, -limit, limit);
  return out;
}

}  // namespace floe::control
