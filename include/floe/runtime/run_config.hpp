// The run-level part of a floe YAML file: LCM URL, clock, seed, process set.
//
//   lcm_url: "udpm://239.255.76.67:7667?ttl=0"
//   seed: 1
//   clock:
//     mode: lockstep          # lockstep | realtime
//     tick: 0.05              # s, lockstep time quantum; every rate must be a whole number of ticks
//     end_time: 1200          # s of mission time
//     time_warp: 1            # realtime only, >= 1: all processes run this much faster than the wall clock
//     barrier_timeout: 10     # s (wall), a lockstep participant silent this long fails the run
//     retry_interval: 0.05    # s (wall), a missing tick_done is re-requested after this
//     startup_timeout: 30     # s (wall), the master waits this long for every participant to be ready
//     master: sim             # the time master's process name
//     event_driven: true      # lockstep: jump to the next time any process has work due
//   processes:
//     sim:     {exec: floe-sim, on_exit: abort}
//     control: {exec: floe-control, after: [sim], on_exit: restart}
//
// Times inside floe are int64 microseconds of mission time ("utime").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "floe/core/config.hpp"

namespace floe::runtime {

enum class ClockMode { Lockstep, Realtime };
enum class OnExit { Abort, Restart };

struct ClockConfig {
  ClockMode mode = ClockMode::Lockstep;
  double tick_s = 0.05;
  double end_time_s = 60.0;
  double time_warp = 1.0;
  double barrier_timeout_s = 10.0;
  double retry_interval_s = 0.05;
  double startup_timeout_s = 30.0;
  std::string master = "sim";
  bool event_driven = true;

  std::int64_t tick_us() const;
  std::int64_t end_utime() const;
};

struct ProcessEntry {
  std::string name;              // the section name, also the process's name on the bus
  std::string exec;              // executable: a name looked up next to `floe`, or a path
  std::vector<std::string> after;// started after these are ready
  OnExit on_exit = OnExit::Abort;
  bool lockstep = true;          // takes part in the lockstep barrier
  double ready_timeout_s = 30.0; // wall s to wait for its first READY status
  double heartbeat_timeout_s = 10.0;  // wall s without a FLOE_STATUS: hung, killed, on_exit applies (0: never)
  int max_restarts = 5;          // under on_exit: restart
  std::vector<std::string> args; // extra command-line arguments
};

// Faults injected on purpose (the `faults:` block), reproducibly: each from
// the run's seed and mission time, never from the wall clock's accidents.
struct StopFault {       // SIGSTOP at mission time `at`, SIGCONT `duration` wall s later
  std::string process;
  double at_s = 0.0;
  double duration_s = 30.0;
};
struct KillFault {       // SIGKILL at mission time `at` (on_exit then applies)
  std::string process;
  double at_s = 0.0;
};
// The receiver name of the launcher's recording of the bus in faults.receive_loss.
inline constexpr const char* kRecordingReceiver = "recording";
struct LossFault {       // each message on `channel` received by `process` is dropped with `probability`
  std::string process = "all";   // a process name, all (every process), or recording (the launcher's recording)
  std::string channel = "all";   // a channel name or all (data channels; the clock protocol is never dropped)
  double probability = 0.0;
};
enum class SensorFaultMode { Freeze, Nan };
struct SensorFault {     // floe-sim's `sensor` (chla | dvl) frozen at its last value or NaN over [at, at + duration)
  std::string sensor;
  double at_s = 0.0;
  double duration_s = 30.0;   // mission s
  SensorFaultMode mode = SensorFaultMode::Freeze;
};
struct FaultConfig {
  std::vector<StopFault> stop;
  std::vector<KillFault> kill;
  std::vector<LossFault> receive_loss;
  std::vector<SensorFault> sensor;
  bool empty() const { return stop.empty() && kill.empty() && receive_loss.empty() && sensor.empty(); }
  // The loss probability for messages on `channel` received by `process` (the largest matching entry).
  double loss_probability(const std::string& process, const std::string& channel) const;
};

// Whether receive-loss injection drops this message: a hash of (seed,
// process, channel, utime, occurrence) against the probability, so the same
// run drops the same messages whatever order they arrive in. `occurrence`
// counts earlier messages with the same channel and utime at this receiver.
bool injected_loss(std::uint64_t seed, const std::string& process, const std::string& channel, std::int64_t utime,
                   std::int64_t occurrence, double probability);

// faults.receive_loss at one receiver (a process, or the recording): decides
// each message of a stream with injected_loss, `occurrence` counting the
// receiver's earlier messages with the same stamp on that stream, interleaved
// with others or not, so a message sent again (a re-requested sample with its
// old stamp, a lockstep resend) is a new draw. The latest 4096 stamps per
// stream are counted.
class LossDraws {
 public:
  LossDraws(const FaultConfig& faults, std::uint64_t seed, std::string receiver)
      : faults_(faults), seed_(seed), receiver_(std::move(receiver)) {}
  // Whether the message stamped `utime` on `stream` is dropped; `channel`
  // picks the faults.receive_loss entries that apply.
  bool drop(const std::string& stream, const std::string& channel, std::int64_t utime);
  std::int64_t dropped() const { return dropped_; }

 private:
  struct Stream {
    double probability = 0.0;
    std::map<std::int64_t, std::int64_t> seen;  // utime -> messages with it so far
  };
  FaultConfig faults_;
  std::uint64_t seed_;
  std::string receiver_;
  std::map<std::string, Stream> streams_;
  std::int64_t dropped_ = 0;
};

// The `report:` block, read by floe launch / floe report after the run
// (report/run_products.hpp); checked here so that a bad value is refused
// before anything starts.
struct ReportConfig {
  double settle_time_s = 30.0;  // s, >= 0: tracking.settled_* start this long after control became active
  double hotspot_level = 1.0;   // mg/m^3, > 0: the Chla level of the hotspot metrics
};

struct RunConfig {
  std::string file;              // the YAML file it came from
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::uint64_t seed = 1;
  ClockConfig clock;
  std::vector<ProcessEntry> processes;  // in start order (a topological order of `after`)
  FaultConfig faults;
  ReportConfig report;

  const ProcessEntry* find(const std::string& name) const;
  // Lockstep participants other than the master, in start order.
  std::vector<std::string> participants() const;
};

// Reads lcm_url, seed, clock and processes from the top level. Other
// top-level keys are component blocks and are left to their loaders.
// Throws floe::core::ConfigError (one line) on any problem, including a
// cycle or an unknown name in `after`.
RunConfig load_run_config(const floe::core::ConfigDocument& doc);

// Top-level keys that belong to the run, not to a component.
const std::vector<std::string>& run_level_keys();

// Microseconds <-> seconds. Rounds to the nearest microsecond.
std::int64_t seconds_to_utime(double seconds);
inline double utime_to_seconds(std::int64_t utime) { return static_cast<double>(utime) * 1e-6; }


}  // namespace floe::runtime
