// runtime/sim_link.hpp: the `sim:` block, the injected sensor faults and the
// Chla archive floe-sim sends samples again from.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "floe/core/config.hpp"
#include "floe/runtime/sim_link.hpp"
#include "../config_fixture.hpp"

using floe::core::ConfigDocument;
using floe::runtime::ChlaArchive;
using floe::runtime::SensorFault;
using floe::runtime::SensorFaultInjector;
using floe::runtime::SensorFaultMode;
using floe::runtime::SimConfig;

namespace {

SimConfig load(const std::string& yaml) {
  return floe::test::load_block<SimConfig>(
      yaml, "sim", [](floe::core::ConfigReader r, SimConfig& c) { floe::runtime::load_sim_config(r, c); });
}

std::string error_of(const std::string& yaml) {
  return floe::test::config_error([&] { load(yaml); });
}

floe_msgs::chla_sample_t chla(std::int64_t utime, double value) {
  floe_msgs::chla_sample_t m{};
  m.utime = utime;
  m.value = value;
  m.position[0] = 1.0;
  return m;
}

floe_msgs::ice_altitude_t dvl(std::int64_t utime, double altitude) {
  floe_msgs::ice_altitude_t m{};
  m.utime = utime;
  m.valid = true;
  m.altitude = altitude;
  m.vehicle_depth = 10.0 + altitude;
  m.max_range = 100.0;
  return m;
}

}  // namespace

TEST(SimConfig, EmptyBlockKeepsTheDefaults) {
  const SimConfig c = load("sim: {}");
  EXPECT_DOUBLE_EQ(c.rate, 20.0);
  EXPECT_DOUBLE_EQ(c.safety_rate, 1.0);
  EXPECT_FALSE(c.stop_on_collision);
  EXPECT_DOUBLE_EQ(c.sensors.chla.rate_hz, 0.2);
  EXPECT_DOUBLE_EQ(c.sensors.dvl.rate_hz, 1.0);
  EXPECT_DOUBLE_EQ(c.sensors.ridges.rate_hz, 1.0);
  EXPECT_DOUBLE_EQ(c.safety.min_clearance_m, 5.0);
  EXPECT_TRUE(c.watchdog.enabled);
  EXPECT_DOUBLE_EQ(c.watchdog.timeout_s, 0.55);
  EXPECT_DOUBLE_EQ(c.watchdog.safe_rpm, 0.0);
  // An absent block is the same as an empty one.
  SimConfig d;
  floe::runtime::load_sim_config(ConfigDocument::from_string("seed: 1", "run.yaml").reader().optional_section("sim"), d);
  EXPECT_DOUBLE_EQ(d.rate, 20.0);
  EXPECT_DOUBLE_EQ(d.sensors.chla.rate_hz, 0.2);
}

TEST(SimConfig, ReadsEveryKey) {
  const SimConfig c = load(R"(
sim:
  rate: 10
  safety_rate: 0.5
  stop_on_collision: true
  sensors:
    chla: {rate: 0.5, noise_std: 0.01}
    dvl: {rate: 2, max_range: 80}
    ridges: {rate: 0.25, all_known: false}
    navigation: {rate: 10}
  safety: {min_clearance: 3, report_cleared: false, refine_iterations: 5}
  watchdog: {enabled: false, timeout: 2, safe_rpm: 300}
)");
  EXPECT_DOUBLE_EQ(c.rate, 10.0);
  EXPECT_DOUBLE_EQ(c.safety_rate, 0.5);
  EXPECT_TRUE(c.stop_on_collision);
  EXPECT_DOUBLE_EQ(c.sensors.chla.rate_hz, 0.5);
  EXPECT_DOUBLE_EQ(c.sensors.chla.noise_std, 0.01);
  EXPECT_DOUBLE_EQ(c.sensors.dvl.rate_hz, 2.0);
  EXPECT_DOUBLE_EQ(c.sensors.dvl.max_range_m, 80.0);
  EXPECT_DOUBLE_EQ(c.sensors.ridges.rate_hz, 0.25);
  EXPECT_FALSE(c.sensors.ridges.all_known);
  EXPECT_DOUBLE_EQ(c.sensors.navigation.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(c.safety.min_clearance_m, 3.0);
  EXPECT_FALSE(c.safety.report_cleared);
  EXPECT_EQ(c.safety.refine_iterations, 5);
  EXPECT_FALSE(c.watchdog.enabled);
  EXPECT_DOUBLE_EQ(c.watchdog.timeout_s, 2.0);
  EXPECT_DOUBLE_EQ(c.watchdog.safe_rpm, 300.0);
}

TEST(SimConfig, BadValuesAreOneLineNamingTheKey) {
  EXPECT_EQ(error_of("sim: {rate: 0}"), "run.yaml: sim.rate: expected a number > 0, got '0'");
  EXPECT_EQ(error_of("sim: {safety_rate: -1}"), "run.yaml: sim.safety_rate: expected a number > 0, got '-1'");
  EXPECT_EQ(error_of("sim: {stop_on_collision: maybe}"),
            "run.yaml: sim.stop_on_collision: expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("sim: {watchdog: {safe_rpm: 2000}}"),
            "run.yaml: sim.watchdog.safe_rpm: expected a number in [0, 1525], got '2000'");
  EXPECT_EQ(error_of("sim: {safety: {min_clearance: -1}}").rfind("run.yaml: sim.safety.min_clearance: expected", 0), 0u);
  EXPECT_EQ(error_of("sim: {sensors: {chla: {rate: 0}}}").rfind("run.yaml: sim.sensors.chla.rate: expected", 0), 0u);
  EXPECT_EQ(error_of("sim: {rates: 20}"), "run.yaml: sim.rates: expected a known key here, got an unknown key");
}

TEST(SensorFaultInjector, NanAndFreezeOverTheirWindowsOnly) {
  SensorFaultInjector faults({SensorFault{"chla", 10.0, 20.0, SensorFaultMode::Freeze},
                              SensorFault{"dvl", 5.0, 5.0, SensorFaultMode::Nan}});
  // Before the window: passed through, nothing announced.
  EXPECT_DOUBLE_EQ(faults.chla(chla(5'000'000, 1.5), 5.0).value, 1.5);
  EXPECT_TRUE(faults.take_announcements().empty());
  // Inside [10, 30): frozen at the last published value, announced once.
  auto m = faults.chla(chla(10'000'000, 2.5), 10.0);
  EXPECT_DOUBLE_EQ(m.value, 1.5);
  EXPECT_EQ(m.utime, 10'000'000);
  EXPECT_DOUBLE_EQ(m.position[0], 1.0);
  EXPECT_EQ(faults.take_announcements(),
            std::vector<std::string>{"injected fault: chla frozen at its last value for 20.000000 s"});
  EXPECT_DOUBLE_EQ(faults.chla(chla(29'000'000, 3.5), 29.0).value, 1.5);
  EXPECT_TRUE(faults.take_announcements().empty());
  // At the end of the window (exclusive): the sensor again.
  EXPECT_DOUBLE_EQ(faults.chla(chla(30'000'000, 4.5), 30.0).value, 4.5);

  // DVL NaN over [5, 10): the altitude alone is NaN.
  const auto d = faults.dvl(dvl(5'000'000, 7.0), 5.0);
  EXPECT_TRUE(std::isnan(d.altitude));
  EXPECT_TRUE(d.valid);
  EXPECT_DOUBLE_EQ(d.vehicle_depth, 17.0);
  EXPECT_EQ(faults.take_announcements(), std::vector<std::string>{"injected fault: dvl returns NaN for 5.000000 s"});
  EXPECT_DOUBLE_EQ(faults.dvl(dvl(10'000'000, 8.0), 10.0).altitude, 8.0);
}

TEST(SensorFaultInjector, FrozenDvlRepeatsTheLastReadingRestamped) {
  SensorFaultInjector faults({SensorFault{"dvl", 2.0, 10.0, SensorFaultMode::Freeze}});
  // A freeze before any reading passes the first one through.
  EXPECT_DOUBLE_EQ(faults.dvl(dvl(2'000'000, 6.0), 2.0).altitude, 6.0);
  const auto d = faults.dvl(dvl(3'000'000, 9.0), 3.0);
  EXPECT_DOUBLE_EQ(d.altitude, 6.0);
  EXPECT_DOUBLE_EQ(d.vehicle_depth, 16.0);
  EXPECT_EQ(d.utime, 3'000'000);
  EXPECT_EQ(faults.take_announcements().size(), 1u);
}

TEST(SensorFaultInjector, FirstListedFaultDecidesAndAChlaFreezeBeforeAnySampleIsZero) {
  SensorFaultInjector faults({SensorFault{"chla", 0.0, 10.0, SensorFaultMode::Freeze},
                              SensorFault{"chla", 5.0, 10.0, SensorFaultMode::Nan}});
  EXPECT_DOUBLE_EQ(faults.chla(chla(0, 2.0), 0.0).value, 0.0);
  EXPECT_DOUBLE_EQ(faults.chla(chla(6'000'000, 2.0), 6.0).value, 0.0);  // still the freeze
  EXPECT_TRUE(std::isnan(faults.chla(chla(11'000'000, 2.0), 11.0).value));
  EXPECT_EQ(faults.take_announcements().size(), 2u);
  // Faults of other sensors leave the messages alone.
  SensorFaultInjector other({SensorFault{"dvl", 0.0, 10.0, SensorFaultMode::Nan}});
  EXPECT_DOUBLE_EQ(other.chla(chla(1'000'000, 2.0), 1.0).value, 2.0);
  EXPECT_TRUE(other.take_announcements().empty());
}

TEST(ChlaArchive, NumbersSamplesAndSendsRequestedRangesAgain) {
  ChlaArchive archive;
  for (int k = 0; k < 5; ++k) EXPECT_EQ(archive.record(chla(k * 5'000'000, 0.1 * k)).seq, k);
  EXPECT_EQ(archive.size(), 5u);
  EXPECT_TRUE(archive.take_requested().empty());
  archive.request(1, 3);    // seq 1, 2
  archive.request(3, -1);   // 3 up to the newest
  archive.request(-2, 1);   // clipped to 0
  archive.request(4, 100);  // clipped to what exists
  const auto again = archive.take_requested();
  std::vector<std::int64_t> seqs;
  for (const auto& m : again) seqs.push_back(m.seq);
  EXPECT_EQ(seqs, (std::vector<std::int64_t>{1, 2, 3, 4, 0, 4}));
  EXPECT_EQ(again.front().utime, 5'000'000);
  EXPECT_DOUBLE_EQ(again.front().value, 0.1);
  // Requests are answered once.
  EXPECT_TRUE(archive.take_requested().empty());
  // A range beyond the samples kept sends nothing; ones recorded later are not in an earlier clip.
  archive.request(7, 9);
  EXPECT_TRUE(archive.take_requested().empty());
}
