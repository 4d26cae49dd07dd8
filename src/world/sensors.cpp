#include "floe/world/sensors.hpp"

#include <algorithm>

#include "floe/core/angles.hpp"

namespace floe::world {

ChlaSample ChlaSensor::measure(const ChlaField& field, const core::MotionState& state, double t_s) {
  ChlaSample s;
  s.t_s = t_s;
  s.position = state.eta.head<3>();
  s.true_value = field.value(s.position);
  s.value = s.true_value + cfg_.noise_std * rng_.normal();
  if (cfg_.clamp_nonnegative) s.value = std::max(s.value, 0.0);
  return s;
}

DvlReading Dvl::measure(const IceCanopy& ice, const core::MotionState& state, double t_s) {
  DvlReading r;
  r.t_s = t_s;
  r.vehicle_depth_m = state.eta[2];
  const double altitude = state.eta[2] - ice.draft_at(state.eta[0], state.eta[1], t_s);
  const double noise = cfg_.noise_std_m * rng_.normal();
  r.valid = altitude <= cfg_.max_range_m;
  r.altitude_m = r.valid ? altitude + noise : 0.0;
  return r;
}

std::vector<RidgeDetection> RidgeDetector::detect(const std::vector<Ridge>& ridges, const core::MotionState& state,
                                                  double t_s) const {
  std::vector<RidgeDetection> out;
  const Eigen::Vector3d p = state.eta.head<3>();
  for (std::size_t i = 0; i < ridges.size(); ++i) {
    const double d = ridges[i].distance(p, t_s);
    if (!cfg_.all_known && d > cfg_.range_m) continue;
    RidgeDetection det;
    det.index = static_cast<int>(i);
    det.ridge = ridges[i];
    det.ridge.center = ridges[i].center_at(t_s);
    det.distance_m = d;
    out.push_back(det);
  }
  return out;
}

core::MotionState NavigationSensor::measure(const core::MotionState& truth, double /*t_s*/) {
  core::MotionState m = truth;
  const auto add = [this](double std, double& v) {
    if (std > 0) v += std * rng_.normal();
  };
  for (int i = 0; i < 3; ++i) add(cfg_.position_noise_std_m, m.eta[i]);
  for (int i = 3; i < 6; ++i) {
    if (cfg_.attitude_noise_std_rad > 0) {
      add(cfg_.attitude_noise_std_rad, m.eta[i]);
      m.eta[i] = core::wrap_pi(m.eta[i]);
    }
  }
  for (int i = 0; i < 3; ++i) add(cfg_.velocity_noise_std_mps, m.nu[i]);
  for (int i = 3; i < 6; ++i) add(cfg_.rate_noise_std_radps, m.nu[i]);
  return m;
}

void load_sensor_config(core::ConfigReader r, SensorConfig& cfg) {
  const auto rate = core::Check<double>{"a rate in (0, 1000] Hz", [](const double& v) { return v > 0 && v <= 1000; }};
  {
    core::ConfigReader c = r.optional_section("chla");
    c.optional("rate", cfg.chla.rate_hz, rate);
    c.optional("noise_std", cfg.chla.noise_std, core::nonnegative());
    c.optional("clamp_nonnegative", cfg.chla.clamp_nonnegative);
    c.finish();
  }
  {
    core::ConfigReader c = r.optional_section("dvl");
    c.optional("rate", cfg.dvl.rate_hz, rate);
    c.optional("max_range", cfg.dvl.max_range_m, core::positive());
    c.optional("noise_std", cfg.dvl.noise_std_m, core::nonnegative());
    c.finish();
  }
  {
    core::ConfigReader c = r.optional_section("ridges");
    c.optional("rate", cfg.ridges.rate_hz, rate);
    c.optional("range", cfg.ridges.range_m, core::nonnegative());
    c.optional("all_known", cfg.ridges.all_known);
    c.finish();
  }
  {
    core::ConfigReader c = r.optional_section("navigation");
    auto& n = cfg.navigation;
    c.optional("rate", n.rate_hz, rate);
    c.optional("position_noise_std", n.position_noise_std_m, core::nonnegative());
    double att_deg = core::rad_to_deg(n.attitude_noise_std_rad);
    c.optional("attitude_noise_std_deg", att_deg, core::nonnegative());
    n.attitude_noise_std_rad = core::deg_to_rad(att_deg);
    c.optional("velocity_noise_std", n.velocity_noise_std_mps, core::nonnegative());
    double rate_deg = core::rad_to_deg(n.rate_noise_std_radps);
    c.optional("rate_noise_std_deg", rate_deg, core::nonnegative());
    n.rate_noise_std_radps = core::deg_to_rad(rate_deg);
    c.finish();
  }
  r.finish();
}

}  // namespace floe::world
