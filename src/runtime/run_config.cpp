#include "floe/runtime/run_config.hpp"

#include "floe/core/random.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

namespace floe::runtime {

using floe::core::ConfigError;
using floe::core::ConfigReader;

std::int64_t seconds_to_utime(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e6)); }

std::int64_t ClockConfig::tick_us() const { return seconds_to_utime(tick_s); }
std::int64_t ClockConfig::end_utime() const { return seconds_to_utime(end_time_s); }

const ProcessEntry* RunConfig::find(const std::string& name) const {
  for (const auto& p : processes)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> RunConfig::participants() const {
  std::vector<std::string> out;
  for (const auto& p : processes)
    if (p.lockstep && p.name != clock.master) out.push_back(p.name);
  return out;
}

const std::vector<std::string>& run_level_keys() {
  // `report` is read by floe launch / floe report after the run (report/run_products.hpp).
  static const std::vector<std::string> keys{"lcm_url", "seed", "clock", "processes", "report", "faults"};
  return keys;
}

namespace {

void load_clock(ConfigReader r, ClockConfig& c) {
  r.optional_enum("mode", c.mode, {{"lockstep", ClockMode::Lockstep}, {"realtime", ClockMode::Realtime}});
  r.optional("tick", c.tick_s, floe::core::in_range(1e-4, 10.0));
  r.optional("end_time", c.end_time_s, floe::core::in_range(0.0, 1e7));
  r.optional("time_warp", c.time_warp, floe::core::in_range(1.0, 1e4));
  r.optional("barrier_timeout", c.barrier_timeout_s, floe::core::in_range(0.01, 3600.0));
  r.optional("retry_interval", c.retry_interval_s, floe::core::in_range(0.001, 60.0));
  r.optional("startup_timeout", c.startup_timeout_s, floe::core::in_range(0.01, 3600.0));
  r.optional("master", c.master);
  r.optional("event_driven", c.event_driven);
  if (c.tick_us() <= 0) r.fail("tick", "a tick of at least 1 us", std::to_string(c.tick_s));
  if (c.end_utime() % c.tick_us() != 0)
    r.fail("end_time", "a whole number of ticks (tick = " + std::to_string(c.tick_s) + " s)",
           "'" + std::to_string(c.end_time_s) + "'");
  r.finish();
}

void load_process(ConfigReader r, ProcessEntry& p) {
  r.required("exec", p.exec, floe::core::non_empty());
  r.optional("after", p.after);
  r.optional_enum("on_exit", p.on_exit, {{"abort", OnExit::Abort}, {"restart", OnExit::Restart}});
  r.optional("lockstep", p.lockstep);
  r.optional("ready_timeout", p.ready_timeout_s, floe::core::in_range(0.01, 3600.0));
  r.optional("heartbeat_timeout", p.heartbeat_timeout_s, floe::core::in_range(0.0, 3600.0));
  r.optional("max_restarts", p.max_restarts, floe::core::int_in_range(0, 1000));
  r.optional("args", p.args);
  r.finish();
}

// Orders processes so that each comes after everything in its `after` list;
// ties keep the file's order.
std::vector<ProcessEntry> start_order(const ConfigReader& r, const std::vector<ProcessEntry>& in) {
  std::map<std::string, const ProcessEntry*> by_name;
  for (const auto& p : in) by_name[p.name] = &p;
  for (const auto& p : in)
    for (const auto& a : p.after)
      if (!by_name.count(a))
        throw ConfigError(r.file() + ": processes." + p.name + ".after: expected names of processes in this file, got '" +
                          a + "'");
  std::vector<ProcessEntry> out;
  std::set<std::string> placed, visiting;
  std::function<void(const ProcessEntry&)> visit = [&](const ProcessEntry& p) {
    if (placed.count(p.name)) return;
    if (visiting.count(p.name))
      throw ConfigError(r.file() + ": processes." + p.name + ".after: expected no cycle, got one through '" + p.name + "'");
    visiting.insert(p.name);
    for (const auto& a : p.after) visit(*by_name[a]);
    visiting.erase(p.name);
    placed.insert(p.name);
    out.push_back(p);
  };
  for (const auto& p : in) visit(p);
  return out;
}

void load_faults(ConfigReader r, FaultConfig& f, const std::set<std::string>& processes) {
  // `all_allowed`: also all (every process) and recording (the launcher's recording of the bus).
  const auto process_name = [&](ConfigReader& e, const std::string& key, std::string& out, bool all_allowed) {
    e.required(key, out, floe::core::non_empty());
    if (!(all_allowed && (out == "all" || out == kRecordingReceiver)) && !processes.count(out))
      e.fail(key, std::string("the name of a process of this file") + (all_allowed ? ", all or recording" : ""),
             "'" + out + "'");
  };
  r.sequence("stop", [&](ConfigReader& e, std::size_t) {
    StopFault s;
    process_name(e, "process", s.process, false);
    e.required("at", s.at_s, floe::core::in_range(0.0, 1e7));
    e.optional("duration", s.duration_s, floe::core::in_range(0.0, 3600.0));
    e.finish();
    f.stop.push_back(s);
  });
  r.sequence("kill", [&](ConfigReader& e, std::size_t) {
    KillFault k;
    process_name(e, "process", k.process, false);
    e.required("at", k.at_s, floe::core::in_range(0.0, 1e7));
    e.finish();
    f.kill.push_back(k);
  });
  r.sequence("receive_loss", [&](ConfigReader& e, std::size_t) {
    LossFault l;
    if (e.has("process")) process_name(e, "process", l.process, true);
    e.optional("channel", l.channel, floe::core::non_empty());
    e.required("probability", l.probability, floe::core::in_range(0.0, 1.0));
    e.finish();
    f.receive_loss.push_back(l);
  });
  r.sequence("sensor", [&](ConfigReader& e, std::size_t) {
    SensorFault s;
    e.required("sensor", s.sensor, floe::core::one_of({"chla", "dvl"}));
    e.required("at", s.at_s, floe::core::in_range(0.0, 1e7));
    e.optional("duration", s.duration_s, floe::core::in_range(0.0, 1e7));
    e.optional_enum("mode", s.mode, {{"freeze", SensorFaultMode::Freeze}, {"nan", SensorFaultMode::Nan}});
    e.finish();
    f.sensor.push_back(s);
  });
  r.finish();
}

}  // namespace

double FaultConfig::loss_probability(const std::string& process, const std::string& channel) const {
  double p = 0.0;
  for (const auto& l : receive_loss) {
    // `all` means every process; the recording is hit only when named.
    const bool receiver = l.process == process || (l.process == "all" && process != kRecordingReceiver);
    if (receiver && (l.channel == "all" || l.channel == channel)) p = std::max(p, l.probability);
  }
  return p;
}

bool injected_loss(std::uint64_t seed, const std::string& process, const std::string& channel, std::int64_t utime,
                   std::int64_t occurrence, double probability) {
  if (!(probability > 0.0)) return false;
  const std::uint64_t h = floe::core::derive_seed(
      seed, "loss/" + process + "/" + channel + "/" + std::to_string(utime) + "/" + std::to_string(occurrence));
  return static_cast<double>(h >> 11) * 0x1.0p-53 < probability;
}

bool LossDraws::drop(const std::string& stream, const std::string& channel, std::int64_t utime) {
  auto it = streams_.find(stream);
  if (it == streams_.end()) {
    Stream st;
    st.probability = faults_.loss_probability(receiver_, channel);
    it = streams_.emplace(stream, st).first;
  }
  Stream& st = it->second;
  if (!(st.probability > 0.0)) return false;
  const std::int64_t occurrence = st.seen[utime]++;
  if (st.seen.size() > 4096) st.seen.erase(st.seen.begin());
  if (!injected_loss(seed_, receiver_, stream, utime, occurrence, st.probability)) return false;
  ++dropped_;
  return true;
}

RunConfig load_run_config(const floe::core::ConfigDocument& doc) {
  RunConfig rc;
  rc.file = doc.file();
  ConfigReader top = doc.reader();
  top.optional("lcm_url", rc.lcm_url, floe::core::Check<std::string>{
      "an LCM URL (udpm://..., memq://, file://...)", [](const std::string& u) {
        return u.rfind("udpm://", 0) == 0 || u.rfind("memq://", 0) == 0 || u.rfind("file://", 0) == 0;
      }});
  // LCM's default TTL is 0; an explicit non-zero TTL would let traffic off the machine.
  if (rc.lcm_url.rfind("udpm://", 0) == 0 && rc.lcm_url.find("ttl=") != std::string::npos &&
      rc.lcm_url.find("ttl=0") == std::string::npos)
    top.fail("lcm_url", "ttl=0 (floe never sends LCM traffic off this machine)", "'" + rc.lcm_url + "'");
  std::int64_t seed = static_cast<std::int64_t>(rc.seed);
  top.optional("seed", seed, floe::core::int64_at_least(0));
  rc.seed = static_cast<std::uint64_t>(seed);
  load_clock(top.optional_section("clock"), rc.clock);

  std::vector<ProcessEntry> entries;
  ConfigReader procs = top.optional_section("processes");
  for (const auto& name : procs.keys()) {
    ProcessEntry p;
    p.name = name;
    load_process(procs.section(name), p);
    entries.push_back(p);
  }
  rc.processes = start_order(procs, entries);
  if (top.has("report")) {
    ConfigReader r = top.section("report");
    r.optional("settle_time", rc.report.settle_time_s, floe::core::in_range(0.0, 1e7));
    r.optional("hotspot_level", rc.report.hotspot_level, floe::core::in_range(1e-9, 1e4));
    r.finish();
  }
  if (top.has("faults")) {
    std::set<std::string> names;
    for (const auto& p : rc.processes) names.insert(p.name);
    load_faults(top.section("faults"), rc.faults, names);
  }
  if (rc.clock.mode == ClockMode::Lockstep && !rc.processes.empty() && !rc.find(rc.clock.master))
    top.fail("clock", "master to name a process of this file", "'" + rc.clock.master + "'");
  return rc;
}

}  // namespace floe::runtime
