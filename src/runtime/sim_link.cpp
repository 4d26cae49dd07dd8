#include "floe/runtime/sim_link.hpp"

#include <algorithm>
#include <limits>

namespace floe::runtime {

void load_sim_config(floe::core::ConfigReader r, SimConfig& c, double rpm_max) {
  floe::world::load_sensor_config(r.optional_section("sensors"), c.sensors);
  floe::world::load_safety_config(r.optional_section("safety"), c.safety);
  r.optional("stop_on_collision", c.stop_on_collision);
  floe::vehicle::load_watchdog_config(r.optional_section("watchdog"), c.watchdog, rpm_max);
  r.optional("rate", c.rate, floe::core::positive());
  r.optional("safety_rate", c.safety_rate, floe::core::positive());
  r.finish();
}

std::optional<SensorFaultMode> SensorFaultInjector::in_force(const std::string& sensor, double t_s) {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const SensorFault& f = faults_[i];
    if (f.sensor != sensor || t_s < f.at_s || t_s >= f.at_s + f.duration_s) continue;
    if (!announced_[i]) {
      announced_[i] = true;
      announcements_.push_back("injected fault: " + sensor +
                               (f.mode == SensorFaultMode::Nan ? " returns NaN" : " frozen at its last value") +
                               " for " + std::to_string(f.duration_s) + " s");
    }
    return f.mode;
  }
  return std::nullopt;
}

floe_msgs::chla_sample_t SensorFaultInjector::chla(floe_msgs::chla_sample_t m, double t_s) {
  if (const auto mode = in_force("chla", t_s))
    m.value = *mode == SensorFaultMode::Nan ? std::numeric_limits<double>::quiet_NaN() : last_chla_;
  last_chla_ = m.value;
  return m;
}

floe_msgs::ice_altitude_t SensorFaultInjector::dvl(floe_msgs::ice_altitude_t m, double t_s) {
  if (const auto mode = in_force("dvl", t_s)) {
    if (*mode == SensorFaultMode::Nan) {
      m.altitude = std::numeric_limits<double>::quiet_NaN();
    } else if (last_dvl_) {
      const std::int64_t utime = m.utime;
      m = *last_dvl_;
      m.utime = utime;
    }
  }
  last_dvl_ = m;
  return m;
}

std::vector<std::string> SensorFaultInjector::take_announcements() {
  std::vector<std::string> out;
  out.swap(announcements_);
  return out;
}

const floe_msgs::chla_sample_t& ChlaArchive::record(floe_msgs::chla_sample_t m) {
  m.seq = static_cast<std::int64_t>(sent_.size());
  sent_.push_back(std::move(m));
  return sent_.back();
}

std::vector<floe_msgs::chla_sample_t> ChlaArchive::take_requested() {
  std::vector<floe_msgs::chla_sample_t> out;
  const auto kept = static_cast<std::int64_t>(sent_.size());
  for (const auto& [from, to] : requests_) {
    const std::int64_t end = to < 0 ? kept : std::min(to, kept);
    for (std::int64_t k = std::max<std::int64_t>(0, from); k < end; ++k) out.push_back(sent_[static_cast<std::size_t>(k)]);
  }
  requests_.clear();
  return out;
}

}  // namespace floe::runtime
