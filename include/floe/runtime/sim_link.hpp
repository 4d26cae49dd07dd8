// floe-sim's runtime side: the `sim:` block of the run file, the injected
// sensor faults (faults.sensor) applied to its sensor messages, and the Chla
// samples it keeps to send again when floe-gp asks for them.
//
//   sim:
//     rate: 20                 # Hz: integrate, publish VEHICLE_STATE / VEHICLE_TRUTH, check safety
//     safety_rate: 1           # Hz: publish the monitor's running statistics (SAFETY_STATUS)
//     stop_on_collision: false # end the mission at the first collision
//     sensors: {...}           # world::load_sensor_config: chla, dvl, ridges, navigation (each with its rate)
//     safety: {...}            # world::load_safety_config: min_clearance, report_cleared, refine_iterations
//     watchdog: {...}          # vehicle::load_watchdog_config: enabled, timeout, safe_rpm
//
// Every key is optional; unknown keys, wrong types and out-of-range values
// are ConfigErrors naming the key (one line, floe::core::ConfigReader). The
// rates are checked against the lockstep tick where the tasks are made
// (period_for_rate, schedule.hpp).
#pragma once

#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/vehicle/remus100.hpp"
#include "floe/vehicle/watchdog.hpp"
#include "floe/world/safety.hpp"
#include "floe/world/sensors.hpp"

namespace floe::runtime {

// The whole `sim:` block (floe-sim), read by load_sim_config alone. Each
// YAML key is the field's name.
struct SimConfig {
  double rate = 20.0;                      // Hz, > 0: the step task (integrate, publish the state, check safety)
  double safety_rate = 1.0;                // Hz, > 0: SAFETY_STATUS
  bool stop_on_collision = false;          // end the mission at the first ice or ridge collision
  floe::world::SensorConfig sensors;       // sensors: {chla, dvl, ridges, navigation}, rates in (0, 1000] Hz
  floe::world::SafetyConfig safety;        // safety: {min_clearance (m), report_cleared, refine_iterations}
  floe::vehicle::WatchdogConfig watchdog;  // watchdog: {enabled, timeout (s), safe_rpm (rpm, <= rpm_max)}
};

// Reads every key of the block and finishes it. rpm_max: the propeller limit
// that watchdog.safe_rpm must respect.
void load_sim_config(floe::core::ConfigReader reader, SimConfig& config,
                     double rpm_max = floe::vehicle::Remus100Parameters{}.rpm_max);

// faults.sensor applied to the messages of the sensors it names (chla, dvl):
// over [at, at + duration) of mission time the sensor returns NaN (mode nan)
// or its last published reading (mode freeze; a Chla value before any
// sample is 0, a DVL reading before any is passed through). Where faults
// overlap, the first listed decides. The messages passed in are the
// sensor's in publication order; what comes out is what to publish.
class SensorFaultInjector {
 public:
  explicit SensorFaultInjector(std::vector<SensorFault> faults) : faults_(std::move(faults)), announced_(faults_.size()) {}

  // The sample to publish at mission time t_s (s): its value NaN or frozen within a chla fault.
  floe_msgs::chla_sample_t chla(floe_msgs::chla_sample_t sample, double t_s);
  // The reading to publish at t_s: altitude NaN, or the last reading restamped, within a dvl fault.
  floe_msgs::ice_altitude_t dvl(floe_msgs::ice_altitude_t reading, double t_s);
  // One line for each fault that came into force since the last call ("injected fault: chla returns
  // NaN for 30.000000 s"), in the order they did; each fault is announced once.
  std::vector<std::string> take_announcements();

 private:
  std::optional<SensorFaultMode> in_force(const std::string& sensor, double t_s);

  std::vector<SensorFault> faults_;
  std::vector<bool> announced_;
  std::vector<std::string> announcements_;
  double last_chla_ = 0.0;                             // the last published Chla value
  std::optional<floe_msgs::ice_altitude_t> last_dvl_;  // the last published DVL reading
};

// The sending side of the Chla sample sequence (the receiving side is
// SampleSequencer, gp_link.hpp): numbers every sample, keeps it as sent, and
// sends the ranges asked for on CHLA_REQUEST again, as first sent.
class ChlaArchive {
 public:
  // Numbers the sample (seq = the number of samples before it), keeps it and returns it.
  const floe_msgs::chla_sample_t& record(floe_msgs::chla_sample_t sample);
  // A request for seq in [from, to) (to < 0: up to the newest) to be sent again.
  void request(std::int64_t from, std::int64_t to) { requests_.emplace_back(from, to); }
  // The samples asked for since the last call, range by range in request order,
  // each range clipped to the samples kept now.
  std::vector<floe_msgs::chla_sample_t> take_requested();
  std::size_t size() const { return sent_.size(); }

 private:
  std::vector<floe_msgs::chla_sample_t> sent_;                    // by seq
  std::vector<std::pair<std::int64_t, std::int64_t>> requests_;  // [from, to) asked for
};

}  // namespace floe::runtime
