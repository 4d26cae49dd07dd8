#include <gtest/gtest.h>

#include "floe/runtime/run_config.hpp"
#include "floe/runtime/schedule.hpp"

using floe::core::ConfigDocument;
using floe::core::ConfigError;
using floe::runtime::ClockMode;
using floe::runtime::load_run_config;

namespace {

std::string error_of(const std::string& yaml) {
  try {
    load_run_config(ConfigDocument::from_string(yaml, "run.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(
lcm_url: "udpm://239.255.76.67:7667?ttl=0"
seed: 3
clock: {mode: lockstep, tick: 0.05, end_time: 10, master: sim}
processes:
  control: {exec: floe-control, after: [sim], on_exit: restart}
  sim: {exec: floe-sim}
)";

}  // namespace

TEST(RunConfig, LoadsAndOrdersProcessesByAfter) {
  const auto rc = load_run_config(ConfigDocument::from_string(kGood, "run.yaml"));
  EXPECT_EQ(rc.seed, 3u);
  EXPECT_EQ(rc.clock.mode, ClockMode::Lockstep);
  EXPECT_EQ(rc.clock.tick_us(), 50000);
  ASSERT_EQ(rc.processes.size(), 2u);
  EXPECT_EQ(rc.processes[0].name, "sim");
  EXPECT_EQ(rc.processes[1].name, "control");
  EXPECT_EQ(rc.participants(), std::vector<std::string>{"control"});
}

TEST(RunConfig, UnknownKey) {
  EXPECT_EQ(error_of("clock: {mode: lockstep, tik: 0.05}"),
            "run.yaml: clock.tik: expected a known key here, got an unknown key");
  EXPECT_EQ(error_of("processes: {sim: {exec: a, on_exti: abort}}"),
            "run.yaml: processes.sim.on_exti: expected a known key here, got an unknown key");
}

TEST(RunConfig, MissingRequiredKey) {
  EXPECT_EQ(error_of("processes: {sim: {after: []}}"),
            "run.yaml: processes.sim.exec: expected a non-empty string, got nothing (the key is missing)");
}

TEST(RunConfig, WrongType) {
  EXPECT_EQ(error_of("clock: {tick: fast}"), "run.yaml: clock.tick: expected a number in [0.0001, 10], got 'fast'");
  EXPECT_EQ(error_of("clock: {mode: sometimes}"),
            "run.yaml: clock.mode: expected one of lockstep, realtime, got 'sometimes'");
  EXPECT_EQ(error_of("seed: 1.5"), "run.yaml: seed: expected an integer >= 0, got '1.5'");
}

TEST(RunConfig, OutOfRange) {
  EXPECT_EQ(error_of("clock: {time_warp: 0.5}"), "run.yaml: clock.time_warp: expected a number in [1, 10000], got '0.5'");
  EXPECT_EQ(error_of("clock: {tick: 0.05, end_time: 10.01}"),
            "run.yaml: clock.end_time: expected a whole number of ticks (tick = 0.050000 s), got '10.010000'");
  EXPECT_EQ(error_of("lcm_url: \"udpm://239.255.76.67:7667?ttl=1\""),
            "run.yaml: lcm_url: expected ttl=0 (floe never sends LCM traffic off this machine), got "
            "'udpm://239.255.76.67:7667?ttl=1'");
}

TEST(RunConfig, BadProcessGraph) {
  EXPECT_EQ(error_of("clock: {master: a}\nprocesses: {a: {exec: x, after: [b]}}"),
            "run.yaml: processes.a.after: expected names of processes in this file, got 'b'");
  EXPECT_NE(error_of("clock: {master: a}\nprocesses: {a: {exec: x, after: [b]}, b: {exec: y, after: [a]}}").find("cycle"),
            std::string::npos);
  EXPECT_EQ(error_of("processes: {a: {exec: x}}"), "run.yaml: clock: expected master to name a process of this file, got 'sim'");
}

TEST(RunConfig, RateMustBeWholeTicks) {
  const auto doc = ConfigDocument::from_string("clock: {tick: 0.05}\nsim: {rate: 3}", "run.yaml");
  const auto rc = load_run_config(doc);
  auto r = doc.section("sim");
  double rate = 0;
  r.optional("rate", rate, floe::core::positive());
  try {
    floe::runtime::period_for_rate(r, "rate", rate, rc.clock);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "run.yaml: sim.rate: expected a rate whose period is a whole number of lockstep ticks (tick = 0.05 "
                 "s), got 3 Hz (period 0.333333 s)");
  }
  // 20 Hz = 1 tick, 0.5 Hz = 40 ticks: fine.
  auto ok = ConfigDocument::from_string("clock: {tick: 0.05}\nsim: {a: 20, b: 0.5}", "run.yaml");
  auto r2 = ok.section("sim");
  EXPECT_EQ(floe::runtime::period_for_rate(r2, "a", 20.0, rc.clock), 50000);
  EXPECT_EQ(floe::runtime::period_for_rate(r2, "b", 0.5, rc.clock), 2000000);
  // Realtime mode does not need whole ticks.
  auto rt = load_run_config(ConfigDocument::from_string("clock: {mode: realtime, tick: 0.05}", "run.yaml"));
  EXPECT_EQ(floe::runtime::period_for_rate(r, "rate", rate, rt.clock), 333333);
  // A key below the block is named by its path; a rate that is not > 0 is refused.
  try {
    floe::runtime::period_for_rate(r, "sensors.chla.rate", 0.0, rc.clock);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "run.yaml: sim.sensors.chla.rate: expected a rate > 0 Hz, got 0.000000");
  }
}

TEST(ClockArithmetic, SecondsAndMicroseconds) {
  EXPECT_EQ(floe::runtime::seconds_to_utime(0.05), 50000);
  EXPECT_EQ(floe::runtime::seconds_to_utime(1200.0), 1200000000);
  EXPECT_EQ(floe::runtime::seconds_to_utime(0.1 + 0.2), 300000);  // rounds, does not truncate
  EXPECT_DOUBLE_EQ(floe::runtime::utime_to_seconds(2500000), 2.5);
}

TEST(RunConfig, FaultsBlock) {
  const auto rc = load_run_config(ConfigDocument::from_string(
      std::string(kGood) +
          "faults:\n"
          "  stop: [{process: control, at: 60, duration: 30}]\n"
          "  kill: [{process: control, at: 100}]\n"
          "  receive_loss: [{probability: 0.1}, {process: control, channel: PLANNER_REFERENCE, probability: 0.3}]\n"
          "  sensor: [{sensor: dvl, at: 50, mode: nan}]\n",
      "run.yaml"));
  ASSERT_EQ(rc.faults.stop.size(), 1u);
  EXPECT_EQ(rc.faults.stop[0].at_s, 60.0);
  EXPECT_EQ(rc.faults.stop[0].duration_s, 30.0);
  EXPECT_EQ(rc.faults.kill[0].process, "control");
  EXPECT_EQ(rc.faults.loss_probability("sim", "VEHICLE_STATE"), 0.1) << "process and channel default to all";
  EXPECT_EQ(rc.faults.loss_probability("control", "PLANNER_REFERENCE"), 0.3) << "the largest matching entry";
  EXPECT_EQ(rc.faults.loss_probability("recording", "VEHICLE_STATE"), 0.0) << "all: every process, not the recording";
  const auto rec = load_run_config(ConfigDocument::from_string(
      std::string(kGood) + "faults: {receive_loss: [{process: recording, probability: 0.2}]}\n", "run.yaml"));
  EXPECT_EQ(rec.faults.loss_probability("recording", "GP_MODEL"), 0.2);
  EXPECT_EQ(rec.faults.loss_probability("sim", "GP_MODEL"), 0.0);
  EXPECT_EQ(rc.faults.sensor[0].mode, floe::runtime::SensorFaultMode::Nan);
  EXPECT_EQ(rc.faults.sensor[0].duration_s, 30.0);
  EXPECT_TRUE(load_run_config(ConfigDocument::from_string(kGood, "run.yaml")).faults.empty());
  EXPECT_NE(error_of(std::string(kGood) + "faults: {stop: [{process: stp, at: 1}]}").find("faults.stop[0].process"),
            std::string::npos)
      << error_of(std::string(kGood) + "faults: {stop: [{process: stp, at: 1}]}");
  EXPECT_NE(error_of(std::string(kGood) + "faults: {receive_loss: [{probability: 1.5}]}").find("probability"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kGood) + "faults: {sensor: [{sensor: sonar, at: 1}]}").find("sensor"),
            std::string::npos);
}

TEST(RunConfig, InjectedLossIsAFunctionOfTheMessageNotOfArrivalOrder) {
  int dropped = 0;
  for (int k = 0; k < 10000; ++k) {
    const bool a = floe::runtime::injected_loss(6, "ltp", "GP_MODEL", 200000 * k, 0, 0.1);
    EXPECT_EQ(a, floe::runtime::injected_loss(6, "ltp", "GP_MODEL", 200000 * k, 0, 0.1));
    dropped += a;
  }
  EXPECT_NEAR(dropped / 10000.0, 0.1, 0.01);
  EXPECT_FALSE(floe::runtime::injected_loss(6, "ltp", "GP_MODEL", 0, 0, 0.0));
  EXPECT_TRUE(floe::runtime::injected_loss(6, "ltp", "GP_MODEL", 0, 0, 1.0));
}

TEST(RunConfig, ReportBlockIsCheckedBeforeTheRun) {
  const auto rc = load_run_config(
      ConfigDocument::from_string(std::string(kGood) + "report: {settle_time: 10, hotspot_level: 1.6}\n", "run.yaml"));
  EXPECT_EQ(rc.report.settle_time_s, 10.0);
  EXPECT_EQ(rc.report.hotspot_level, 1.6);
  EXPECT_NE(error_of(std::string(kGood) + "report: {hotspot_level: -1}").find("report.hotspot_level"), std::string::npos);
  EXPECT_NE(error_of(std::string(kGood) + "report: {settle: 1}").find("report.settle"), std::string::npos);
}
