// The vehicle's own actuator watchdog, as a REMUS's low-level firmware has
// one: when no actuator command has arrived for longer than `timeout`, the
// fins are centred and the propeller held at `safe_rpm`, until commands come
// again. floe-sim runs it between the bus and the integrator.
//
//   command_received(stamp, cmd)   on receipt, with the command's own time stamp (s)
//   apply(t) -> cmd                the command to hold from mission time t:
//       the last command             while t − last stamp ≤ timeout (or before any command)
//       {rudder 0, stern 0, safe_rpm} otherwise (engaged)
//
// Before the first command the watchdog is not armed: the simulator holds its
// initial command (all zero), which is already centred fins and no thrust.
//
// Why safe_rpm = 0 by default: the watchdog knows nothing of the world (no
// map, no navigation at this layer). With centred fins any forward thrust is
// a straight line into whatever lies ahead: the box face within 150 s at
// 2 m/s, or a ridge. Stopped, the neutrally buoyant REMUS coasts to rest
// within about 25 m (surge damping), levels itself (the CG is 2 cm below the
// CB) and keeps its depth: a state floe-control can recover from when it
// comes back, and the one a dead controller is least likely to make worse.
// A field team that prefers steerage way sets safe_rpm (e.g. 500 rpm ≈
// 0.84 m/s, spec §9): with centred fins that too holds depth (tested), but
// not position.
//
// Default timeout: floe::core::default_max_age(20 Hz) = 0.55 s, three periods
// of floe-control's 20 Hz commands with the 0.5 s jitter floor (see
// floe/core/input_age.hpp).
//
// Events: apply() records when the watchdog engaged and released
// (engagements(), last_engaged_at(), last_released_at(), and the transition
// of the latest call in transition()). Pure: no clock, no LCM.
#pragma once

#include <optional>

#include "floe/core/config.hpp"
#include "floe/core/input_age.hpp"
#include "floe/core/vehicle_types.hpp"

namespace floe::vehicle {

struct WatchdogConfig {
  bool enabled = true;
  double timeout_s = floe::core::default_max_age(20.0);  // s without a command before it engages, > 0
  double safe_rpm = 0.0;                                   // rpm held while engaged, [0, rpm_max]
};

// The `watchdog` block (reader ON the block; floe-sim's `sim.watchdog`, a
// block of the simulator's own so that other readers of `vehicle`, such as
// `floe vehicle replay`, are not concerned): {enabled: true, timeout: 0.55,
// safe_rpm: 0}. rpm_max: the propeller limit the safe setting must respect.
// Calls r.finish().
void load_watchdog_config(floe::core::ConfigReader r, WatchdogConfig& cfg, double rpm_max = 1525.0);

class ActuatorWatchdog {
 public:
  struct Transition {
    double t_s = 0.0;        // the apply() time at which it changed (s)
    bool engaged = false;    // true: engaged, false: released
    double since_s = 0.0;    // engaged: the last command's stamp; released: when it had engaged (s)
  };

  // std::invalid_argument for a non-positive or non-finite timeout or a
  // negative / non-finite safe_rpm.
  explicit ActuatorWatchdog(const WatchdogConfig& cfg = {});

  // On receipt, with the simulator's mission time now if known. False
  // (ignored) for a non-finite stamp, one older than the newest or more than
  // the timeout ahead of now, or a command with a non-finite field.
  bool command_received(double stamp_s, const floe::core::ActuatorCommand& cmd,
                        std::optional<double> now_s = std::nullopt);

  // The command to hold from mission time t_s on.
  floe::core::ActuatorCommand apply(double t_s);

  bool engaged() const { return engaged_; }
  int engagements() const { return engagements_; }
  double time_engaged() const { return time_engaged_; }  // s engaged, summed over apply() intervals
  std::optional<double> last_engaged_at() const { return engaged_at_; }
  std::optional<double> last_released_at() const { return released_at_; }
  const std::optional<Transition>& transition() const { return transition_; }  // of the latest apply()
  floe::core::ActuatorCommand safe_command() const { return {0.0, 0.0, cfg_.safe_rpm}; }
  const WatchdogConfig& config() const { return cfg_; }

 private:
  WatchdogConfig cfg_;
  floe::core::InputAge age_;
  floe::core::ActuatorCommand last_;
  bool engaged_ = false;
  int engagements_ = 0;
  double time_engaged_ = 0.0;
  std::optional<double> t_prev_;
  std::optional<double> engaged_at_, released_at_;
  std::optional<Transition> transition_;
};

}  // namespace floe::vehicle
