#include "run_report.hpp"

#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/tick_t.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <vector>

#include "floe/core/json.hpp"
#include "floe/runtime/log.hpp"

namespace fs = std::filesystem;

namespace floe::app {

namespace {

struct RunTotals {
  std::map<std::string, std::size_t> channel_counts;
  std::vector<floe_msgs::mission_event_t> events;
  std::map<std::string, floe_msgs::process_status_t> last_status;
  std::int64_t last_tick_utime = 0;
  std::int64_t first_tick_wall_us = -1, last_tick_wall_us = -1;
  std::int64_t ticks = 0;
};

RunTotals read_totals(const std::string& log) {
  RunTotals t;
  floe::runtime::for_each_log_record(log, [&](const floe::runtime::LogRecord& r) {
    ++t.channel_counts[r.channel];
    if (r.channel == "FLOE_TICK") {
      floe_msgs::tick_t tick;
      if (!floe::runtime::decode_record(r, tick)) return;
      if (t.first_tick_wall_us < 0) t.first_tick_wall_us = r.timestamp_us;
      t.last_tick_wall_us = r.timestamp_us;
      if (tick.utime >= t.last_tick_utime) t.last_tick_utime = tick.utime;
      ++t.ticks;
    } else if (r.channel == "MISSION_EVENT") {
      floe_msgs::mission_event_t e;
      if (!floe::runtime::decode_record(r, e)) return;
      t.events.push_back(e);
      if (e.kind == floe_msgs::mission_event_t::END_OF_MISSION) {
        t.last_tick_utime = std::max(t.last_tick_utime, e.utime);
        t.last_tick_wall_us = r.timestamp_us;
      }
    } else if (r.channel == "FLOE_STATUS") {
      floe_msgs::process_status_t s;
      if (floe::runtime::decode_record(r, s)) t.last_status[s.name] = s;
    }
  });
  return t;
}

const char* kind_name(std::int8_t k) {
  switch (k) {
    case floe_msgs::mission_event_t::INFO: return "info";
    case floe_msgs::mission_event_t::CLEARANCE_WARNING: return "clearance_warning";
    case floe_msgs::mission_event_t::CLEARANCE_CLEARED: return "clearance_cleared";
    case floe_msgs::mission_event_t::COLLISION_ICE: return "collision_ice";
    case floe_msgs::mission_event_t::COLLISION_RIDGE: return "collision_ridge";
    case floe_msgs::mission_event_t::LEFT_BOX: return "left_box";
    case floe_msgs::mission_event_t::FAULT: return "fault";
    case floe_msgs::mission_event_t::PLANNER_FAILURE: return "planner_failure";
    case floe_msgs::mission_event_t::END_OF_MISSION: return "end_of_mission";
    default: return "unknown";
  }
}

}  // namespace

void finish_run_folder(const std::string& dir, bool figures) {
  const fs::path log = fs::path(dir) / "run.lcmlog";
  floe::core::JsonWriter w(true);
  w.begin_object();
  if (!fs::exists(log)) {
    w.field("error", std::string("no run.lcmlog in the run folder"));
  } else {
    const RunTotals t = read_totals(log.string());
    const double mission_s = static_cast<double>(t.last_tick_utime) * 1e-6;
    const double wall_s =
        t.first_tick_wall_us < 0 ? 0.0 : static_cast<double>(t.last_tick_wall_us - t.first_tick_wall_us) * 1e-6;
    w.key("run").begin_object();
    w.field("mission_time_s", mission_s);
    w.field("wall_time_s", wall_s);
    w.field("real_time_factor", wall_s > 0 ? mission_s / wall_s : 0.0);
    w.field("ticks", t.ticks);
    w.field("ticks_per_wall_second", wall_s > 0 ? static_cast<double>(t.ticks) / wall_s : 0.0);
    w.end_object();
    w.key("channels").begin_object();
    for (const auto& [c, n] : t.channel_counts) w.field(c, n);
    w.end_object();
    w.key("events").begin_array();
    for (const auto& e : t.events) {
      w.begin_object();
      w.field("t", static_cast<double>(e.utime) * 1e-6);
      w.field("source", e.source);
      w.field("kind", std::string(kind_name(e.kind)));
      w.field("text", e.text);
      w.end_object();
    }
    w.end_array();
    w.key("processes").begin_object();
    for (const auto& [name, s] : t.last_status) {
      w.key(name).begin_object();
      w.field("warnings", static_cast<std::int64_t>(s.num_warnings));
      w.field("last_warning", s.last_warning);
      w.field("error", s.error);
      w.key("tasks").begin_array();
      for (int i = 0; i < s.num_tasks; ++i) {
        w.begin_object();
        w.field("name", s.task_name[i]);
        w.field("rate_hz", s.task_rate_hz[i]);
        w.field("runs", s.task_runs[i]);
        w.field("max_duration_s", s.task_max_duration_s[i]);
        w.field("overruns", s.task_overruns[i]);
        w.end_object();
      }
      w.end_array();
      w.end_object();
    }
    w.end_object();
  }
  w.end_object();
  std::ofstream(fs::path(dir) / "summary.json") << w.str() << "\n";
  (void)figures;
}

}  // namespace floe::app
