// The vehicle's actuator watchdog (include/floe/vehicle/watchdog.hpp): the
// pure class, its config block, and the REMUS-100 left with the command a
// hung floe-control held (rudder +15°, stern +6°, the spiral).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

#include "floe/core/angles.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"
#include "floe/vehicle/watchdog.hpp"

using floe::core::ActuatorCommand;
using floe::core::deg_to_rad;
using floe::vehicle::ActuatorWatchdog;
using floe::vehicle::WatchdogConfig;

namespace {

const ActuatorCommand kHardOver{deg_to_rad(15.0), deg_to_rad(6.0), 1200.0};

}  // namespace

TEST(ActuatorWatchdog, PassesCommandsWhileFreshAndZeroesTheFinsAfterTheTimeout) {
  ActuatorWatchdog w;  // 0.55 s, 0 rpm
  EXPECT_DOUBLE_EQ(w.config().timeout_s, 0.55);
  // Not armed before the first command: the initial (zero) command holds.
  EXPECT_EQ(w.apply(0.0).rudder_rad, 0.0);
  EXPECT_FALSE(w.engaged());
  ASSERT_TRUE(w.command_received(1.0, kHardOver));
  EXPECT_EQ(w.apply(1.05).rudder_rad, kHardOver.rudder_rad);
  EXPECT_EQ(w.apply(1.55).stern_rad, kHardOver.stern_rad);  // at the limit: still the command
  EXPECT_FALSE(w.transition());
  const ActuatorCommand safe = w.apply(1.6);
  EXPECT_EQ(safe.rudder_rad, 0.0);
  EXPECT_EQ(safe.stern_rad, 0.0);
  EXPECT_EQ(safe.rpm, 0.0);
  ASSERT_TRUE(w.transition());
  EXPECT_TRUE(w.transition()->engaged);
  EXPECT_DOUBLE_EQ(w.transition()->since_s, 1.0);
  EXPECT_EQ(w.engagements(), 1);
  EXPECT_DOUBLE_EQ(*w.last_engaged_at(), 1.6);
  w.apply(3.0);
  EXPECT_FALSE(w.transition());  // reported once
  // Commands again: released, and the new command holds.
  ActuatorCommand c{0.01, -0.02, 900.0};
  w.command_received(3.0, c);
  EXPECT_EQ(w.apply(3.05).rpm, 900.0);
  ASSERT_TRUE(w.transition());
  EXPECT_FALSE(w.transition()->engaged);
  EXPECT_DOUBLE_EQ(w.transition()->since_s, 1.6);
  EXPECT_DOUBLE_EQ(*w.last_released_at(), 3.05);
  EXPECT_NEAR(w.time_engaged(), 3.05 - 1.6, 1e-12);
}

TEST(ActuatorWatchdog, HoldsTheConfiguredPropellerSetting) {
  WatchdogConfig cfg;
  cfg.safe_rpm = 500.0;
  cfg.timeout_s = 2.0;
  ActuatorWatchdog w(cfg);
  w.command_received(0.0, kHardOver);
  EXPECT_EQ(w.apply(2.0).rudder_rad, kHardOver.rudder_rad);
  const ActuatorCommand safe = w.apply(2.05);
  EXPECT_EQ(safe.rpm, 500.0);
  EXPECT_EQ(safe.rudder_rad, 0.0);
}

TEST(ActuatorWatchdog, DisabledHoldsTheLastCommand) {
  WatchdogConfig cfg;
  cfg.enabled = false;
  ActuatorWatchdog w(cfg);
  w.command_received(0.0, kHardOver);
  EXPECT_EQ(w.apply(100.0).rudder_rad, kHardOver.rudder_rad);
  EXPECT_FALSE(w.engaged());
}

TEST(ActuatorWatchdog, IgnoresBadAndReorderedCommands) {
  ActuatorWatchdog w;
  EXPECT_TRUE(w.command_received(2.0, kHardOver));
  EXPECT_FALSE(w.command_received(1.9, ActuatorCommand{}));  // older than the newest
  EXPECT_FALSE(w.command_received(2.1, ActuatorCommand{std::nan(""), 0.0, 0.0}));
  EXPECT_FALSE(w.command_received(std::nan(""), ActuatorCommand{}));
  EXPECT_EQ(w.apply(2.2).rudder_rad, kHardOver.rudder_rad);
  EXPECT_FALSE(w.apply(2.6).rudder_rad == kHardOver.rudder_rad);  // 0.6 s after the last good one
}

TEST(ActuatorWatchdog, RejectsBadSettings) {
  WatchdogConfig cfg;
  cfg.timeout_s = 0.0;
  EXPECT_THROW(ActuatorWatchdog{cfg}, std::invalid_argument);
  cfg = {};
  cfg.safe_rpm = -1.0;
  EXPECT_THROW(ActuatorWatchdog{cfg}, std::invalid_argument);
}

namespace {

std::string config_error(const std::string& yaml) {
  try {
    const auto doc = floe::core::ConfigDocument::from_string(yaml, "run.yaml");
    WatchdogConfig cfg;
    floe::vehicle::load_watchdog_config(doc.section("sim").section("watchdog"), cfg);
  } catch (const floe::core::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(WatchdogConfigBlock, LoadsKeysWithRangesAndOneLineErrors) {
  const auto doc =
      floe::core::ConfigDocument::from_string("sim: {watchdog: {enabled: false, timeout: 2, safe_rpm: 400}}", "r");
  WatchdogConfig cfg;
  floe::vehicle::load_watchdog_config(doc.section("sim").section("watchdog"), cfg);
  EXPECT_FALSE(cfg.enabled);
  EXPECT_DOUBLE_EQ(cfg.timeout_s, 2.0);
  EXPECT_DOUBLE_EQ(cfg.safe_rpm, 400.0);
  EXPECT_EQ(config_error("sim: {watchdog: {safe_rpm: 2000}}"),
            "run.yaml: sim.watchdog.safe_rpm: expected a number in [0, 1525], got '2000'");
  EXPECT_EQ(config_error("sim: {watchdog: {timeout: 0}}"),
            "run.yaml: sim.watchdog.timeout: expected a number in [0.01, 3600], got '0'");
  EXPECT_EQ(config_error("sim: {watchdog: {timeout_s: 1}}"),
            "run.yaml: sim.watchdog.timeout_s: expected a known key here, got an unknown key");
}

namespace {

struct Drift {
  double depth_change = 0.0;      // |z(end) − z(0)| (m)
  double max_depth_change = 0.0;  // max |z − z(0)| (m)
  double distance = 0.0;          // horizontal distance from the start (m)
  double final_speed = 0.0;       // m/s
  double max_fin = 0.0;           // largest actual fin angle after engagement + 1 s (rad)
};

// The vehicle at 2 m/s, 12 m, receiving the hard-over command at 20 Hz until
// floe-control hangs at t = 5 s; then 120 s with only the watchdog.
Drift hung_controller(const WatchdogConfig& cfg) {
  const floe::vehicle::Remus100 model;
  floe::vehicle::VehicleState x0 = floe::vehicle::VehicleState::Zero();
  x0(floe::vehicle::kX) = 150.0;
  x0(floe::vehicle::kY) = 150.0;
  x0(floe::vehicle::kZ) = 12.0;
  x0(floe::vehicle::kU) = 2.0;
  x0(floe::vehicle::kRpm) = 1200.0;
  floe::vehicle::IntegratorOptions options;
  options.method = floe::vehicle::IntegratorOptions::Method::Adams;
  options.rtol = options.atol = 1e-6;
  floe::vehicle::VehicleIntegrator vehicle(model, options, x0, 0.0);
  ActuatorWatchdog watchdog(cfg);
  const double dt = 0.05, hang = 5.0, end = hang + 120.0;
  Drift d;
  const double z0 = x0(floe::vehicle::kZ);
  for (int k = 0; k * dt < end; ++k) {
    const double t = k * dt;
    if (t < hang) watchdog.command_received(t, kHardOver);
    vehicle.set_command(watchdog.apply(t));
    vehicle.advance_to(t + dt);
    const auto& x = vehicle.state();
    d.max_depth_change = std::max(d.max_depth_change, std::abs(x(floe::vehicle::kZ) - z0));
    if (t > hang + cfg.timeout_s + 1.0)
      d.max_fin = std::max({d.max_fin, std::abs(x(floe::vehicle::kDeltaR)), std::abs(x(floe::vehicle::kDeltaS))});
  }
  const auto& x = vehicle.state();
  d.depth_change = std::abs(x(floe::vehicle::kZ) - z0);
  d.distance = std::hypot(x(floe::vehicle::kX) - 150.0, x(floe::vehicle::kY) - 150.0);
  d.final_speed = x.segment<3>(floe::vehicle::kU).norm();
  return d;
}

void report(const std::string& name, const Drift& d) {
  std::cout << "[watchdog] " << name << ": depth change " << d.depth_change << " m (max " << d.max_depth_change
            << " m), distance " << d.distance << " m, final speed " << d.final_speed << " m/s, max fin after "
            << floe::core::rad_to_deg(d.max_fin) << " deg\n";
}

}  // namespace

TEST(ActuatorWatchdogOnTheVehicle, AHungControllerDoesNotSpiralDown) {
  const Drift stopped = hung_controller(WatchdogConfig{});
  report("safe_rpm 0", stopped);
  EXPECT_LT(stopped.max_fin, deg_to_rad(0.1));    // fins centred within a second of the timeout
  EXPECT_LT(stopped.max_depth_change, 3.0);       // m over 120 s
  EXPECT_LT(stopped.distance, 60.0);              // coasts to rest
  EXPECT_LT(stopped.final_speed, 0.1);

  WatchdogConfig slow;
  slow.safe_rpm = 500.0;
  const Drift steerage = hung_controller(slow);
  report("safe_rpm 500", steerage);
  EXPECT_LT(steerage.max_fin, deg_to_rad(0.1));
  EXPECT_LT(steerage.max_depth_change, 3.0);
}

TEST(ActuatorWatchdogOnTheVehicle, WithoutItTheHeldCommandSpiralsDown) {
  // The fault the watchdog is there for (issue 12: 90 m in a 30 m box): the
  // same run with the watchdog disabled must fail the bound above.
  WatchdogConfig off;
  off.enabled = false;
  const Drift held = hung_controller(off);
  report("disabled", held);
  EXPECT_GT(held.max_depth_change, 3.0);
}
