#include "floe/runtime/channels.hpp"
#include "floe/report/run_products.hpp"

#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/safety_status_t.hpp>
#include <floe_msgs/tick_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/core/json.hpp"
#include "floe/report/actuators.hpp"
#include "floe/report/gp_metrics.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/log.hpp"
#include "floe/world/world.hpp"

namespace ch = floe::runtime::channels;

namespace fs = std::filesystem;

namespace floe::report {

namespace {

using floe::runtime::decode_record;
using floe::runtime::LogRecord;

double seconds(std::int64_t utime) { return static_cast<double>(utime) * 1e-6; }

struct Stats {
  std::size_t n = 0;
  double median = NAN, p95 = NAN, max = NAN, mean = NAN;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  s.median = at(0.5);
  s.p95 = at(0.95);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

void write_stats(floe::core::JsonWriter& w, const std::string& key, const Stats& s) {
  w.key(key).begin_object();
  w.field("n", s.n).field("median", s.median).field("p95", s.p95).field("max", s.max).field("mean", s.mean);
  w.end_object();
}

struct PlanRow {
  double t;
  std::string planner;
  int samples, iterations, status, winner, starts;
  double solve_time_s;
  bool fresh;
};

struct PlannerLog {
  std::vector<double> solve_times;
  std::vector<double> iterations;
  // The fresh plans that Ipopt solved (iterations > 0: not a certified STP reference).
  std::vector<double> ipopt_solve_times, ipopt_iterations;
  std::vector<std::pair<double, double>> solve_time_vs_samples;  // (n, s)
  std::map<int, std::size_t> statuses;
  std::size_t failures = 0;       // solves that did not give a new plan
  std::size_t fallbacks = 0;      // plans in force that are not fresh solutions
  std::size_t non_warm_wins = 0;  // a start other than 0 won
  std::size_t plans = 0;
};

const char* status_name(int s) {
  switch (s) {
    case floe_msgs::plan_t::SOLVED: return "solved";
    case floe_msgs::plan_t::ACCEPTABLE: return "acceptable";
    case floe_msgs::plan_t::INFEASIBLE: return "infeasible";
    case floe_msgs::plan_t::ITERATION_LIMIT: return "iteration_limit";
    case floe_msgs::plan_t::TIME_LIMIT: return "time_limit";
    case floe_msgs::plan_t::ERROR: return "error";
    case floe_msgs::plan_t::FALLBACK: return "fallback";
    default: return "unknown";
  }
}

const char* event_kind_name(std::int8_t k) {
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

std::string csv_text(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n') c = ';';
  return s;
}

struct RunLog {
  std::vector<floe_msgs::vehicle_state_t> truth;
  std::map<std::int64_t, floe_msgs::actuator_command_t> commands;
  std::set<std::int64_t> sample_seqs;
  std::vector<floe_msgs::planner_reference_t> references;
  std::vector<floe_msgs::chla_sample_t> samples;
  std::vector<floe_msgs::mission_event_t> events;
  std::optional<floe_msgs::safety_status_t> safety;
  std::map<std::string, floe_msgs::process_status_t> last_status;
  std::map<std::string, PlannerLog> planners;
  std::map<int, std::size_t> reference_sources;
  std::vector<floe_msgs::gp_model_t> gp_models;
  std::vector<PlanRow> plan_rows;
  std::int64_t ticks = 0, last_utime = 0;
  std::int64_t first_tick_wall = -1, last_wall = -1;
};

RunLog read_run_log(const std::string& path) {
  RunLog L;
  floe::runtime::for_each_log_record(path, [&](const LogRecord& r) {
    const std::string& c = r.channel;
    if (c == ch::kTick.name) {
      floe_msgs::tick_t t;
      if (!decode_record(r, t) || t.end_of_run) return;
      if (L.first_tick_wall < 0) L.first_tick_wall = r.timestamp_us;
      L.last_wall = r.timestamp_us;
      L.ticks = std::max(L.ticks, t.seq + 1);
      L.last_utime = std::max(L.last_utime, t.utime);
    } else if (c == ch::kVehicleTruth.name) {
      floe_msgs::vehicle_state_t m;
      if (decode_record(r, m)) L.truth.push_back(m);
    } else if (c == ch::kActuatorCommand.name) {
      floe_msgs::actuator_command_t m;
      if (decode_record(r, m)) L.commands[m.utime] = m;
    } else if (c == ch::kPlannerReference.name) {
      floe_msgs::planner_reference_t m;
      if (decode_record(r, m)) {
        L.references.push_back(m);
        ++L.reference_sources[m.source];
      }
    } else if (c == ch::kChlaSample.name) {
      floe_msgs::chla_sample_t m;
      if (decode_record(r, m) && L.sample_seqs.insert(m.seq).second) L.samples.push_back(m);  // once: sent again on request
    } else if (c == ch::kMissionEvent.name) {
      floe_msgs::mission_event_t m;
      if (!decode_record(r, m)) return;
      L.events.push_back(m);
      if (m.kind == floe_msgs::mission_event_t::END_OF_MISSION) {
        L.last_utime = std::max(L.last_utime, m.utime);
        L.last_wall = r.timestamp_us;
      }
    } else if (c == ch::kSafetyStatus.name) {
      floe_msgs::safety_status_t m;
      if (decode_record(r, m) && (!L.safety || m.utime >= L.safety->utime)) L.safety = m;
    } else if (c == ch::kStatus.name) {
      floe_msgs::process_status_t m;
      if (decode_record(r, m)) L.last_status[m.name] = m;
    } else if (c == ch::kLtpPlan.name || c == ch::kStpPlan.name) {
      floe_msgs::plan_t m;
      if (!decode_record(r, m)) return;
      PlannerLog& p = L.planners[c == ch::kLtpPlan.name ? "ltp" : "stp"];
      ++p.plans;
      ++p.statuses[m.status];
      if (m.in_force_is_new) {
        p.solve_times.push_back(m.solve_time_s);
        p.iterations.push_back(m.iterations);
        if (m.iterations > 0) {
          p.ipopt_solve_times.push_back(m.solve_time_s);
          p.ipopt_iterations.push_back(m.iterations);
        }
        p.solve_time_vs_samples.emplace_back(m.gp_samples, m.solve_time_s);
        if (m.winning_start > 0) ++p.non_warm_wins;
      } else {
        ++p.failures;
      }
      if (m.status == floe_msgs::plan_t::FALLBACK) ++p.fallbacks;
      L.plan_rows.push_back(PlanRow{seconds(m.utime), c == ch::kLtpPlan.name ? "ltp" : "stp", m.gp_samples, m.iterations,
                                    m.status, m.winning_start, m.num_starts, m.solve_time_s, m.in_force_is_new != 0});
    } else if (c == ch::kGpModel.name) {
      floe_msgs::gp_model_t m;
      if (decode_record(r, m)) L.gp_models.push_back(std::move(m));
    }
  });
  // A recording repaired in lockstep holds the messages it got from resends
  // where they came in, later than their time: put each stream in time order
  // (stable, so a clean recording's order stays as it is).
  const auto by_time = [](auto& v) {
    std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.utime < b.utime; });
  };
  by_time(L.truth);
  by_time(L.references);
  by_time(L.samples);
  by_time(L.events);
  by_time(L.gp_models);
  std::stable_sort(L.plan_rows.begin(), L.plan_rows.end(),
                   [](const PlanRow& a, const PlanRow& b) { return a.t < b.t; });
  return L;
}

// What the run folder's config.yaml says (absent or unreadable: defaults;
// the summary is then written from the log alone).
struct FolderConfig {
  ProductOptions options;
  floe::world::WorldConfig world;
  bool have_world = false;
  floe::gp::GpConfig gp;
  std::uint64_t seed = 1;
  double max_lead_m = 4.0;  // stp.max_lead: the lead rule's sphere
};

// What could not be read or written while making the products: each line
// goes into summary.json ("product_errors"), so a product made from defaults
// says so.
using Problems = std::vector<std::string>;

FolderConfig read_folder_config(const fs::path& dir, Problems& problems) {
  FolderConfig f;
  const fs::path cfg = dir / "config.yaml";
  if (!fs::exists(cfg)) return f;
  try {
    const auto doc = floe::core::ConfigDocument::load_file(cfg.string());
    if (doc.reader().has("report")) {
      auto r = doc.section("report");
      r.optional("settle_time", f.options.settle_time_s, floe::core::nonnegative());
      r.optional("hotspot_level", f.options.hotspot_level, floe::core::Check<double>{});
    }
    if (doc.reader().has("world")) {
      floe::world::load_world_config(doc.section("world"), f.world);
      f.have_world = true;
    }
    if (doc.reader().has("seed")) f.seed = doc.root()["seed"].as<std::uint64_t>();
    if (doc.reader().has("stp")) {
      const YAML::Node lead = doc.root()["stp"]["max_lead"];
      if (lead) f.max_lead_m = lead.as<double>();
    }
    if (doc.reader().has("gp")) floe::gp::load_gp_config(doc.section("gp"), f.gp);
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.rfind(cfg.string(), 0) != 0) what = cfg.string() + ": " + what;
    problems.push_back(what + " (the products use the defaults for what it did not give)");
  }
  return f;
}

// The canopy the simulator flew under (same config and seed), for the figures.
void write_ice_csv(const fs::path& dir, const FolderConfig& folder, Problems& problems) {
  if (!folder.have_world) return;
  try {
    floe::world::build_world(folder.world, floe::world::world_seed(folder.seed)).ice.save_csv((dir / "ice.csv").string());
  } catch (const std::exception& e) {
    problems.push_back((dir / "ice.csv").string() + ": not written: " + e.what());
  }
}

// What trajectory.csv's rows give the summary's tracking and actuators blocks.
struct TrackingFigures {
  std::vector<double> err3, errz, err3_settled, errz_settled;  // |e| and |e_z| (m), all and after settling
  double max_shallower = NAN;  // max of z_ref - z_true (m): what the planners' clearance margin must cover
  std::int64_t active_since = -1;
  std::vector<ActuatorSample> commands;  // the active commands (fin activity, report/actuators.hpp)
};

// The command stamped nearest to `utime`, within kCommandMatchUs: in
// lockstep the one of the same tick, in realtime (where stamps differ) the
// closest one; end() when none is that close.
constexpr std::int64_t kCommandMatchUs = 100000;
std::map<std::int64_t, floe_msgs::actuator_command_t>::const_iterator nearest_command(
    const std::map<std::int64_t, floe_msgs::actuator_command_t>& commands, std::int64_t utime) {
  auto after = commands.lower_bound(utime);
  auto best = commands.end();
  if (after != commands.end()) best = after;
  if (after != commands.begin()) {
    auto before = std::prev(after);
    if (best == commands.end() || utime - before->first < best->first - utime) best = before;
  }
  if (best == commands.end() || std::llabs(best->first - utime) > kCommandMatchUs) return commands.end();
  return best;
}

// trajectory.csv: truth joined with the command nearest in time (of the same tick in lockstep).
TrackingFigures write_trajectory_csv(const fs::path& dir, const RunLog& L, const ProductOptions& opt) {
  TrackingFigures f;
  {
    std::ofstream out(dir / "trajectory.csv");
    out << "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,rpm,cmd_rudder,cmd_stern,cmd_rpm,"
           "ref_x,ref_y,ref_z,ref_vx,ref_vy,ref_vz,err_x,err_y,err_z,active\n";
    char buf[64];
    auto num = [&](double v) {
      std::snprintf(buf, sizeof buf, "%.9g", v);
      return std::string(buf);
    };
    for (const auto& s : L.truth) {
      out << num(seconds(s.utime));
      for (double v : s.eta) out << "," << num(v);
      for (double v : s.nu) out << "," << num(v);
      out << "," << num(s.rudder_rad) << "," << num(s.stern_rad) << "," << num(s.rpm);
      const auto it = nearest_command(L.commands, s.utime);
      if (it == L.commands.end() || !it->second.active) {
        out << ",,,,,,,,,,,,,0\n";
        continue;
      }
      const auto& c = it->second;
      if (f.active_since < 0) f.active_since = s.utime;
      double e[3];
      for (int i = 0; i < 3; ++i) e[i] = s.eta[i] - c.reference_position[i];
      out << "," << num(c.rudder_rad) << "," << num(c.stern_rad) << "," << num(c.rpm);
      for (double v : c.reference_position) out << "," << num(v);
      for (double v : c.reference_velocity) out << "," << num(v);
      for (double v : e) out << "," << num(v);
      out << ",1\n";
      const double n3 = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
      f.err3.push_back(n3);
      f.errz.push_back(std::fabs(e[2]));
      if (!(f.max_shallower >= -e[2])) f.max_shallower = -e[2];
      if (seconds(s.utime - f.active_since) >= opt.settle_time_s) {
        f.err3_settled.push_back(n3);
        f.errz_settled.push_back(std::fabs(e[2]));
      }
      f.commands.push_back(ActuatorSample{seconds(s.utime), c.rudder_rad, c.stern_rad, c.rpm});
    }
  }
  return f;
}

struct SampleFigures {
  std::vector<double> values;  // mg/m^3, in log order
  double first_hot = NAN;      // s, the first sample at or above the hotspot level
  std::size_t hot = 0;         // samples at or above it
};

// samples.csv: each sample with the true field value there.
SampleFigures write_samples_csv(const fs::path& dir, const RunLog& L, const floe::world::ChlaField& chla,
                                const ProductOptions& opt) {
  SampleFigures f;
  {
    std::ofstream out(dir / "samples.csv");
    out << "t,seq,x,y,z,value,true_value\n";
    char line[256];
    for (const auto& s : L.samples) {
      const Eigen::Vector3d p(s.position[0], s.position[1], s.position[2]);
      std::snprintf(line, sizeof line, "%.6f,%lld,%.9g,%.9g,%.9g,%.9g,%.9g\n", seconds(s.utime),
                    static_cast<long long>(s.seq), p.x(), p.y(), p.z(), s.value, chla.value(p));
      out << line;
      f.values.push_back(s.value);
      if (s.value >= opt.hotspot_level) {
        ++f.hot;
        if (std::isnan(f.first_hot)) f.first_hot = seconds(s.utime);
      }
    }
  }
  return f;
}

void write_events_csv(const fs::path& dir, const RunLog& L) {
  {
    std::ofstream out(dir / "events.csv");
    out << "t,source,kind,severity,ridge,x,y,z,value,text\n";
    char line[160];
    for (const auto& e : L.events) {
      std::snprintf(line, sizeof line, "%.6f,%s,%s,%d,%d,%.9g,%.9g,%.9g,%.9g,", seconds(e.utime), e.source.c_str(),
                    event_kind_name(e.kind), e.severity, e.ridge, e.position[0], e.position[1], e.position[2], e.value);
      out << line << csv_text(e.text) << "\n";
    }
  }
}

void write_planner_timing_csv(const fs::path& dir, const RunLog& L) {
  if (!L.plan_rows.empty()) {
    std::ofstream out(dir / "planner_timing.csv");
    out << "t,planner,gp_samples,solve_time_s,iterations,status,winning_start,starts,fresh\n";
    char line[160];
    for (const auto& r : L.plan_rows) {
      std::snprintf(line, sizeof line, "%.3f,%s,%d,%.9g,%d,%s,%d,%d,%d\n", r.t, r.planner.c_str(), r.samples,
                    r.solve_time_s, r.iterations, status_name(r.status), r.winner, r.starts, r.fresh ? 1 : 0);
      out << line;
    }
  }
}

// run.json's verdict ("" when the launcher wrote none).
std::string read_verdict(const fs::path& dir, Problems& problems) {
  const fs::path path = dir / "run.json";
  if (!fs::exists(path)) return "";
  try {
    const auto run = floe::core::ConfigDocument::load_file(path.string());
    if (run.root()["verdict"]) return run.root()["verdict"].as<std::string>();
  } catch (const std::exception& e) {
    problems.push_back(path.string() + ": no verdict read: " + e.what());
  }
  return "";
}

void write_summary_json(const fs::path& dir, const RunLog& L, const ProductOptions& opt, const FolderConfig& folder,
                        const floe::world::ChlaField& chla, const TrackingFigures& tracking,
                        const SampleFigures& sampled, const std::string& verdict, const Problems& problems) {
  const floe::world::WorldConfig& world_cfg = folder.world;
  const bool have_world = folder.have_world;
  const floe::gp::GpConfig& gp_cfg = folder.gp;
  const auto& [err3, errz, err3_settled, errz_settled, max_shallower, active_since, commands] = tracking;
  const auto& [values, first_hot, hot] = sampled;
  floe::core::JsonWriter w(true);
  w.begin_object();
  {
    const double mission_s = seconds(L.last_utime);
    const double wall_s = L.first_tick_wall < 0 ? 0.0 : static_cast<double>(L.last_wall - L.first_tick_wall) * 1e-6;
    w.key("run").begin_object();
    w.field("verdict", verdict);
    w.field("mission_time_s", mission_s);
    w.field("wall_time_s", wall_s);
    w.field("real_time_factor", wall_s > 0 ? mission_s / wall_s : 0.0);
    w.field("ticks", L.ticks);
    w.field("ticks_per_wall_second", wall_s > 0 ? static_cast<double>(L.ticks) / wall_s : 0.0);
    w.end_object();
  }
  if (L.safety) {
    const auto& s = *L.safety;
    w.key("safety").begin_object();
    w.field("source", std::string("floe-sim safety monitor on the true vehicle"));
    w.field("checks", s.checks);
    w.field("min_clearance_required_m", s.min_clearance_required);
    w.field("min_ice_clearance_m", s.min_clearance);
    w.field("min_ice_clearance_t", seconds(s.min_clearance_utime));
    w.field("min_ridge_value", s.min_ridge_value);
    w.field("min_ridge_value_t", seconds(s.min_ridge_utime));
    w.field("min_ridge_index", s.min_ridge_index);
    w.field("clearance_warnings", s.clearance_warnings);
    w.field("ice_collisions", s.ice_collisions);
    w.field("ridge_collisions", s.ridge_collisions);
    w.field("collisions", s.ice_collisions + s.ridge_collisions);
    w.field("box_exits", s.box_exits);
    w.field("time_outside_box_s", s.time_outside_box_s);
    if (have_world) {
      // How far the true vehicle got outside the box, and below its floor (m).
      double outside = 0.0, below = 0.0;
      for (const auto& t : L.truth) {
        const Eigen::Vector3d p(t.eta[0], t.eta[1], t.eta[2]);
        outside = std::max(outside, world_cfg.box.distance_outside(p));
        below = std::max(below, p.z() - world_cfg.box.max.z());
      }
      w.field("max_outside_box_m", outside);
      w.field("deepest_below_box_m", below);
    }
    w.field("time_in_warning_s", s.time_in_warning_s);
    w.field("time_in_collision_s", s.time_in_collision_s);
    w.end_object();
  }
  if (!err3.empty()) {
    auto rms = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x * x;
      return v.empty() ? NAN : std::sqrt(s / static_cast<double>(v.size()));
    };
    auto mx = [](const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); };
    w.key("tracking").begin_object();
    w.field("what", std::string("|p_true - p_ref| at the same mission time (m)"));
    w.field("active_from_t", seconds(active_since));
    w.field("settle_time_s", opt.settle_time_s);
    w.field("rms_m", rms(err3)).field("max_m", mx(err3));
    w.field("rms_depth_m", rms(errz)).field("max_depth_m", mx(errz));
    w.field("max_shallower_m", max_shallower);  // vehicle above the reference: toward the ice
    w.field("settled_rms_m", rms(err3_settled)).field("settled_max_m", mx(err3_settled));
    w.field("settled_rms_depth_m", rms(errz_settled)).field("settled_max_depth_m", mx(errz_settled));
    w.end_object();
    // Commanded fin activity while the controller was active (report/actuators.hpp:
    // sign changes outside a 0.05 deg deadband, time at the limits).
    const ActuatorLimits limits;
    const ActuatorMetrics a = actuator_metrics(commands, limits);
    w.key("actuators").begin_object();
    w.field("deadband_deg", floe::core::rad_to_deg(limits.deadband));
    w.field("stern_sign_changes", a.stern.sign_changes).field("stern_sign_changes_per_min", a.stern.sign_changes_per_min);
    w.field("rudder_sign_changes", a.rudder.sign_changes).field("rudder_sign_changes_per_min", a.rudder.sign_changes_per_min);
    w.field("stern_saturated_share", a.stern.saturated_share).field("rudder_saturated_share", a.rudder.saturated_share);
    w.field("stern_rms_deg", floe::core::rad_to_deg(a.stern.rms)).field("rudder_rms_deg", floe::core::rad_to_deg(a.rudder.rms));
    w.field("rpm_mean", a.rpm_mean).field("rpm_saturated_share", a.rpm_saturated_share);
    w.end_object();
  }
  {
    const Stats v = stats_of(values);
    w.key("samples").begin_object();
    w.field("count", v.n);
    w.field("mean_chla", v.mean);
    w.field("max_chla", v.max);
    w.field("hotspot_level", opt.hotspot_level);
    w.field("time_to_first_hotspot_sample_s", first_hot);
    w.field("fraction_at_or_above_hotspot", v.n ? static_cast<double>(hot) / static_cast<double>(v.n) : NAN);
    w.end_object();
  }
  if (!L.planners.empty()) {
    w.key("planners").begin_object();
    for (const auto& [name, p] : L.planners) {
      w.key(name).begin_object();
      w.field("plans", p.plans);
      write_stats(w, "solve_time_s", stats_of(p.solve_times));
      write_stats(w, "iterations", stats_of(p.iterations));
      // The Ipopt path alone (fresh plans with iterations > 0), and its iterations in all.
      w.key("ipopt").begin_object();
      write_stats(w, "solve_time_s", stats_of(p.ipopt_solve_times));
      write_stats(w, "iterations", stats_of(p.ipopt_iterations));
      double total = 0.0;
      for (double i : p.ipopt_iterations) total += i;
      w.field("iterations_total", total);
      w.end_object();
      w.field("failures", p.failures);
      w.field("fallbacks", p.fallbacks);
      w.field("non_warm_start_wins", p.non_warm_wins);
      w.key("statuses").begin_object();
      for (const auto& [s, n] : p.statuses) w.field(status_name(s), n);
      w.end_object();
      w.end_object();
    }
    w.end_object();
    if (!L.reference_sources.empty()) {
      w.key("reference_sources").begin_object();
      static const char* names[] = {"stp_solution", "stp_previous", "safe_fallback", "scripted", "hold"};
      for (const auto& [s, n] : L.reference_sources) w.field(s >= 0 && s < 5 ? names[s] : "unknown", n);
      w.end_object();
      // The STP's lead rule (planner_reference_t.lead_distance >= max_lead: the
      // planner state was pulled back toward the vehicle that cycle).
      std::int64_t engaged = 0, held_off = 0, engagements = 0;
      bool was = false;
      for (const auto& r : L.references) {
        const bool on = r.lead_distance >= folder.max_lead_m - 1e-9;
        engaged += on;
        held_off += r.lead_distance > folder.max_lead_m + 1e-6;
        engagements += on && !was;
        was = on;
      }
      w.key("lead_rule").begin_object();
      w.field("max_lead_m", folder.max_lead_m);
      w.field("cycles", static_cast<std::int64_t>(L.references.size()));
      w.field("engaged_cycles", engaged).field("held_off_cycles", held_off).field("engagements", engagements);
      w.field("engaged_share", L.references.empty() ? 0.0 : static_cast<double>(engaged) / L.references.size());
      w.end_object();
    }
  }
  if (have_world) write_world_json(w, world_cfg);  // what the figures draw
  if (!L.gp_models.empty())
    write_gp_metrics(w, L.gp_models, gp_cfg.options, chla, world_cfg.box, opt.hotspot_level, dir.string());
  w.key("processes").begin_object();
  for (const auto& [name, s] : L.last_status) {
    w.key(name).begin_object();
    w.field("warnings", static_cast<std::int64_t>(s.num_warnings));
    w.field("last_warning", s.last_warning);
    w.field("error", s.error);
    std::int64_t overruns = 0;
    w.key("tasks").begin_array();
    for (int i = 0; i < s.num_tasks; ++i) {
      overruns += s.task_overruns[i];
      w.begin_object();
      w.field("name", s.task_name[i]).field("rate_hz", s.task_rate_hz[i]).field("runs", s.task_runs[i]);
      w.field("max_duration_s", s.task_max_duration_s[i]).field("overruns", s.task_overruns[i]);
      w.end_object();
    }
    w.end_array();
    w.field("deadline_misses", overruns);
    w.end_object();
  }
  w.end_object();
  {
    // Faults: every FAULT event (a death or hang named by the launcher, an
    // injected fault, the failsafe or the watchdog engaging), and the time the
    // control flew the failsafe (from "failsafe engaged" to "hand-back complete",
    // or to the end of the log).
    w.key("faults").begin_object();
    std::int64_t count = 0, engagements = 0;
    double in_failsafe = 0.0, engaged_at = -1.0;
    w.key("list").begin_array();
    for (const auto& e : L.events) {
      if (e.kind == floe_msgs::mission_event_t::FAULT) {
        ++count;
        w.begin_object();
        w.field("t", seconds(e.utime)).field("source", e.source).field("text", e.text);
        w.end_object();
      }
      if (e.source != "control") continue;
      if (e.text.find("failsafe engaged") != std::string::npos && engaged_at < 0) {
        engaged_at = seconds(e.utime);
        ++engagements;
      } else if (e.text.find("hand-back complete") != std::string::npos && engaged_at >= 0) {
        in_failsafe += seconds(e.utime) - engaged_at;
        engaged_at = -1.0;
      }
    }
    if (engaged_at >= 0) in_failsafe += seconds(L.last_utime) - engaged_at;
    w.end_array();
    w.field("count", count);
    w.field("failsafe_engagements", engagements);
    w.field("time_in_failsafe_s", in_failsafe);
    w.end_object();
  }
  w.key("events").begin_array();
  for (const auto& e : L.events) {
    w.begin_object();
    w.field("t", seconds(e.utime)).field("source", e.source).field("kind", std::string(event_kind_name(e.kind)));
    w.field("text", e.text);
    w.end_object();
  }
  w.end_array();
  if (!problems.empty()) {
    w.key("product_errors").begin_array();
    for (const auto& p : problems) w.value(p);
    w.end_array();
  }
  w.end_object();
  // Written whole or not at all (a reader never sees half a summary).
  const fs::path tmp = dir / "summary.json.tmp";
  std::ofstream(tmp) << w.str() << "\n";
  fs::rename(tmp, dir / "summary.json");
}

void write_products(const fs::path& dir, const ProductOptions& opt, const FolderConfig& folder, Problems problems) {
  const fs::path log = dir / "run.lcmlog";
  if (!fs::exists(log)) throw std::runtime_error(log.string() + ": no log in the run folder");
  write_ice_csv(dir, folder, problems);
  const floe::world::ChlaField chla(folder.world.chla_blobs);
  const RunLog L = read_run_log(log.string());
  const TrackingFigures tracking = write_trajectory_csv(dir, L, opt);
  const SampleFigures sampled = write_samples_csv(dir, L, chla, opt);
  write_events_csv(dir, L);
  write_planner_timing_csv(dir, L);
  const std::string verdict = read_verdict(dir, problems);
  write_summary_json(dir, L, opt, folder, chla, tracking, sampled, verdict, problems);
}

}  // namespace

void write_world_json(floe::core::JsonWriter& w, const floe::world::WorldConfig& world_cfg) {
  w.key("world").begin_object();
  w.field("box_min", std::vector<double>{world_cfg.box.min.x(), world_cfg.box.min.y(), world_cfg.box.min.z()});
  w.field("box_max", std::vector<double>{world_cfg.box.max.x(), world_cfg.box.max.y(), world_cfg.box.max.z()});
  w.key("ridges").begin_array();
  for (const auto& r : world_cfg.ridges) {
    w.begin_object();
    w.field("center", std::vector<double>{r.center.x(), r.center.y(), r.center.z()});
    w.field("semi_axes", std::vector<double>{r.semi_axes.x(), r.semi_axes.y(), r.semi_axes.z()});
    w.field("yaw", r.yaw);
    w.end_object();
  }
  w.end_array();
  w.key("chla_blobs").begin_array();
  for (const auto& b : world_cfg.chla_blobs) {
    w.begin_object();
    w.field("center", std::vector<double>{b.center.x(), b.center.y(), b.center.z()});
    w.field("lengthscales", std::vector<double>{b.lengthscales.x(), b.lengthscales.y(), b.lengthscales.z()});
    w.field("amplitude", b.amplitude);
    w.end_object();
  }
  w.end_array();
  w.end_object();
}

void write_run_products(const std::string& run_dir) {
  Problems problems;
  const FolderConfig folder = read_folder_config(run_dir, problems);
  write_products(run_dir, folder.options, folder, std::move(problems));
}

void write_run_products(const std::string& run_dir, const ProductOptions& opt) {
  Problems problems;
  const FolderConfig folder = read_folder_config(run_dir, problems);
  write_products(run_dir, opt, folder, std::move(problems));
}

}  // namespace floe::report
