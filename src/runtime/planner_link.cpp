#include "floe/runtime/planner_link.hpp"

#include "floe/core/limits.hpp"

#include "floe/runtime/process.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "floe/core/angles.hpp"
#include "floe/planning/config.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/world/box.hpp"

namespace floe::runtime {

using floe::core::ConfigReader;
using floe::core::deg_to_rad;

namespace {

void read_interval(ConfigReader& r, const std::string& key, floe::planning::Interval& out, double scale) {
  std::array<double, 2> v{out.lo / scale, out.hi / scale};
  r.optional(key, v, floe::core::Check<std::array<double, 2>>{
      "[lo, hi] with lo <= hi", [](const std::array<double, 2>& a) { return a[0] <= a[1]; }});
  out.lo = v[0] * scale;
  out.hi = v[1] * scale;
}

void load_lawnmower(ConfigReader r, floe::planning::LawnmowerSpec& l) {
  r.optional("box_min", l.box_min);
  r.optional("box_max", l.box_max);
  r.optional("spacing", l.spacing, floe::core::in_range(1.0, 1000.0));
  r.optional("depths", l.depths);
  std::string along = l.along_north ? "north" : "east";
  r.optional("along", along, floe::core::one_of({"north", "east"}));
  l.along_north = along == "north";
  r.optional("capture_radius", l.capture_radius, floe::core::in_range(0.5, 100.0));
  r.optional("escape", l.escape);
  if (l.depths.empty()) r.fail("depths", "at least one depth", "an empty sequence");
  if (!(l.box_min.array() < l.box_max.array()).all()) r.fail("box_max", "a corner above box_min on both axes", "");
  r.finish();
}

// planner.box_margin: auto (absent) or metres in [0, 1000].
void load_box_margin(ConfigReader& r, PlannerSettings& s) {
  if (!r.has("box_margin")) {
    r.raw("box_margin");
    return;
  }
  const YAML::Node n = r.raw("box_margin");
  if (n.IsScalar() && n.Scalar() == "auto") {
    s.box_margin.reset();
    return;
  }
  double m = 0.0;
  r.optional("box_margin", m, floe::core::Check<double>{"auto or a margin in metres in [0, 1000]",
                                                        [](double v) { return v >= 0.0 && v <= 1000.0; }});
  s.box_margin = m;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string interval_text(const floe::planning::Interval& i) {
  return "[" + num(i.lo) + ", " + num(i.hi) + "]";
}

}  // namespace

floe::world::BoxMargin box_margin(const floe::core::ConfigDocument& doc, const PlannerSettings& s) {
  if (s.box_margin) return floe::world::BoxMargin{*s.box_margin, *s.box_margin};
  floe::planning::StpConfig stp;
  floe::planning::load_stp_config(doc.optional_section("stp"), stp);
  return floe::world::automatic_box_margin(stp.max_lead, s.bounds.u.hi, 1.0 / stp.rate, s.ridge_margin);
}

floe::world::BoxMargin apply_box_margin(const floe::core::ConfigDocument& doc, PlannerSettings& s) {
  const floe::world::BoxMargin margin = box_margin(doc, s);
  floe::world::MissionBox box;
  floe::world::load_mission_box(doc.optional_section("world").optional_section("box"), box);
  const floe::world::MissionBox inner = box.inset(margin.horizontal, margin.vertical);
  floe::planning::Interval* axes[3] = {&s.bounds.x, &s.bounds.y, &s.bounds.z};
  const char* names[3] = {"x", "y", "z"};
  const std::string where = doc.file() + ": planner.box_margin";
  const std::string rule = " (planner.bounds inside world.box by the box margin " + num(margin.horizontal) + " m, " +
                           num(margin.vertical) + " m vertically)";
  for (int i = 0; i < 3; ++i) {
    axes[i]->lo = std::max(axes[i]->lo, inner.min[i]);
    axes[i]->hi = std::min(axes[i]->hi, inner.max[i]);
    if (axes[i]->lo > axes[i]->hi)
      throw floe::core::ConfigError(where + ": expected position bounds left on " + names[i] + rule + ", got none: " +
                                    interval_text(*axes[i]));
  }
  if (s.kind == PlannerKind::Lawnmower) {
    const auto& l = s.lawnmower;
    for (int i = 0; i < 2; ++i)
      if (l.box_min[i] < axes[i]->lo || l.box_max[i] > axes[i]->hi)
        throw floe::core::ConfigError(doc.file() + ": planner.lawnmower: expected a survey inside the planners' " +
                                      names[i] + " bounds " + interval_text(*axes[i]) + rule + ", got [" +
                                      num(l.box_min[i]) + ", " +
                                      num(l.box_max[i]) + "]");
    for (const double z : l.depths)
      if (z < s.bounds.z.lo || z > s.bounds.z.hi)
        throw floe::core::ConfigError(doc.file() + ": planner.lawnmower.depths: expected depths inside the planners' z bounds " +
                                      interval_text(s.bounds.z) + rule + ", got " + num(z));
  }
  return margin;
}

void load_planner_settings(ConfigReader r, PlannerSettings& s) {
  r.optional_enum("kind", s.kind, {{"adaptive", PlannerKind::Adaptive}, {"lawnmower", PlannerKind::Lawnmower}});
  auto b = r.optional_section("bounds");
  read_interval(b, "x", s.bounds.x, 1.0);
  read_interval(b, "y", s.bounds.y, 1.0);
  read_interval(b, "z", s.bounds.z, 1.0);
  read_interval(b, "theta_deg", s.bounds.theta, deg_to_rad(1.0));
  read_interval(b, "u", s.bounds.u, 1.0);
  read_interval(b, "q_deg", s.bounds.q, deg_to_rad(1.0));
  read_interval(b, "r_deg", s.bounds.r, deg_to_rad(1.0));
  if (s.bounds.theta.lo <= -floe::core::limits::kMaxPitchBound || s.bounds.theta.hi >= floe::core::limits::kMaxPitchBound)
    b.fail("theta_deg", "pitch bounds within (-89, 89) degrees", "");
  if (s.bounds.u.lo <= 0) b.fail("u", "a surge speed range above 0 m/s", std::to_string(s.bounds.u.lo));
  b.finish();
  r.optional("min_clearance", s.min_clearance, floe::core::in_range(0.0, 100.0));
  r.optional("clearance_margin", s.clearance_margin, floe::core::in_range(0.0, 50.0));
  r.optional("ridge_margin", s.ridge_margin, floe::core::in_range(0.0, 100.0));
  r.optional("default_draft", s.default_draft, floe::core::in_range(0.0, 100.0));
  load_box_margin(r, s);
  load_lawnmower(r.optional_section("lawnmower"), s.lawnmower);
  r.finish();
}

floe::planning::SolverOptions process_solver_options(floe::planning::SolverOptions o, bool lockstep) {
  if (lockstep) o.max_wall_time = 0.0;
  o.clock = wall_clock_seconds;
  return o;
}

bool usable_ice_reading(const floe_msgs::ice_altitude_t& m) {
  return std::isfinite(m.vehicle_depth) && std::isfinite(m.max_range) && (!m.valid || std::isfinite(m.altitude));
}

double ice_draft(const PlannerSettings& s, const std::optional<floe_msgs::ice_altitude_t>& ice) {
  if (!ice) return s.default_draft;
  if (!ice->valid) return std::max(0.0, ice->vehicle_depth - ice->max_range);
  return std::max(0.0, ice->vehicle_depth - ice->altitude);
}

floe::planning::Constraints make_constraints(const PlannerSettings& s, const std::optional<floe_msgs::ice_altitude_t>& ice,
                                             const std::optional<floe_msgs::ridge_detections_t>& ridges) {
  floe::planning::Constraints c;
  c.bounds = s.bounds;
  c.ice_draft = ice_draft(s, ice);
  c.min_clearance = s.min_clearance + s.clearance_margin;
  if (ridges) {
    for (int i = 0; i < ridges->num_ridges; ++i) {
      floe::planning::Ridge r;
      r.center = Eigen::Vector3d(ridges->center[i][0], ridges->center[i][1], ridges->center[i][2]);
      // The planners take the ridge as detected, yaw included (planning::Ridge::yaw),
      // each semi-axis inflated by the margin.
      const Eigen::Vector3d ax(ridges->semi_axes[i][0], ridges->semi_axes[i][1], ridges->semi_axes[i][2]);
      r.yaw = ridges->yaw[i];
      r.semi_axes = ax + Eigen::Vector3d::Constant(s.ridge_margin);
      c.ridges.push_back(r);
    }
  }
  return c;
}

std::int8_t status_code(floe::planning::SolveStatus s) {
  using S = floe::planning::SolveStatus;
  switch (s) {
    case S::Solved: return floe_msgs::plan_t::SOLVED;
    case S::Acceptable: return floe_msgs::plan_t::ACCEPTABLE;
    case S::Infeasible: return floe_msgs::plan_t::INFEASIBLE;
    case S::IterationLimit: return floe_msgs::plan_t::ITERATION_LIMIT;
    case S::TimeLimit: return floe_msgs::plan_t::TIME_LIMIT;
    case S::Error: return floe_msgs::plan_t::ERROR;
  }
  return floe_msgs::plan_t::ERROR;
}

floe_msgs::plan_t to_message(const floe::planning::Plan& plan, const std::string& planner) {
  floe_msgs::plan_t m{};
  m.utime = seconds_to_utime(plan.t0);
  m.valid_from_utime = m.utime;
  m.planner = planner;
  m.dt = plan.dt;
  for (int i = 0; i < 5; ++i) m.initial_state[i] = plan.initial_state[i];
  m.num_steps = plan.steps();
  m.inputs.resize(static_cast<std::size_t>(m.num_steps));
  m.states.resize(static_cast<std::size_t>(m.num_steps));
  for (int k = 0; k < m.num_steps; ++k) {
    m.inputs[k] = {plan.inputs(0, k), plan.inputs(1, k), plan.inputs(2, k)};
    m.states[k] = {plan.states(0, k), plan.states(1, k), plan.states(2, k), plan.states(3, k), plan.states(4, k)};
  }
  return m;
}

floe::planning::Plan from_message(const floe_msgs::plan_t& m) {
  floe::planning::Plan p;
  p.t0 = utime_to_seconds(m.utime);
  p.dt = m.dt;
  for (int i = 0; i < 5; ++i) p.initial_state[i] = m.initial_state[i];
  p.inputs.resize(3, m.num_steps);
  p.states.resize(5, m.num_steps);
  for (int k = 0; k < m.num_steps; ++k) {
    for (int i = 0; i < 3; ++i) p.inputs(i, k) = m.inputs[k][i];
    for (int i = 0; i < 5; ++i) p.states(i, k) = m.states[k][i];
  }
  return p;
}

}  // namespace floe::runtime
