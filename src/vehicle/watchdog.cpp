#include "floe/vehicle/watchdog.hpp"

#include <cmath>
#include <stdexcept>

namespace floe::vehicle {

namespace {

floe::core::InputAge make_age(const WatchdogConfig& cfg) {
  if (!(cfg.timeout_s > 0.0) || !std::isfinite(cfg.timeout_s))
    throw std::invalid_argument("ActuatorWatchdog: timeout must be > 0 s and finite");
  if (!(cfg.safe_rpm >= 0.0) || !std::isfinite(cfg.safe_rpm))
    throw std::invalid_argument("ActuatorWatchdog: safe_rpm must be >= 0 and finite");
  return floe::core::InputAge("actuator command", cfg.timeout_s);
}

}  // namespace

void load_watchdog_config(floe::core::ConfigReader r, WatchdogConfig& cfg, double rpm_max) {
  r.optional("enabled", cfg.enabled);
  r.optional("timeout", cfg.timeout_s, floe::core::in_range(0.01, 3600.0));
  r.optional("safe_rpm", cfg.safe_rpm, floe::core::in_range(0.0, rpm_max));
  r.finish();
}

ActuatorWatchdog::ActuatorWatchdog(const WatchdogConfig& cfg) : cfg_(cfg), age_(make_age(cfg)) {}

bool ActuatorWatchdog::command_received(double stamp_s, const floe::core::ActuatorCommand& cmd,
                                        std::optional<double> now_s) {
  if (!std::isfinite(cmd.rudder_rad) || !std::isfinite(cmd.stern_rad) || !std::isfinite(cmd.rpm)) return false;
  if (!age_.stamp(stamp_s, now_s)) return false;
  last_ = cmd;
  return true;
}

floe::core::ActuatorCommand ActuatorWatchdog::apply(double t_s) {
  transition_.reset();
  if (engaged_ && t_prev_ && t_s > *t_prev_) time_engaged_ += t_s - *t_prev_;
  t_prev_ = t_s;
  // Armed by the first command; `waiting` (nothing yet) holds the initial command.
  const bool stale = cfg_.enabled && age_.received() && age_.at(t_s).stale();
  if (stale != engaged_) {
    Transition tr;
    tr.t_s = t_s;
    tr.engaged = stale;
    if (stale) {
      ++engagements_;
      engaged_at_ = t_s;
      tr.since_s = *age_.last_stamp();
    } else {
      released_at_ = t_s;
      tr.since_s = engaged_at_.value_or(t_s);
    }
    transition_ = tr;
    engaged_ = stale;
  }
  return engaged_ ? safe_command() : last_;
}

}  // namespace floe::vehicle
