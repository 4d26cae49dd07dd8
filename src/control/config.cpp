#include "floe/control/config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace floe::control {

using floe::core::ConfigReader;
using floe::core::deg_to_rad;
using floe::core::in_range;
using floe::core::nonnegative;
using floe::core::positive;
using floe::core::rad_to_deg;

namespace {

// Reads an angle given in degrees into a radian field.
void optional_deg(ConfigReader& r, const std::string& key, double& rad, const floe::core::Check<double>& check) {
  double deg = rad_to_deg(rad);
  r.optional(key, deg, check);
  rad = deg_to_rad(deg);
}

// angle_units: the integral limit is in degrees (fin loops) or rpm (speed).
void load_pid(ConfigReader r, PidGains& g, bool angle_units) {
  r.optional("kp", g.kp, nonnegative());
  r.optional("ki", g.ki, nonnegative());
  r.optional("kd", g.kd, nonnegative());
  if (angle_units)
    optional_deg(r, "integral_limit_deg", g.integral_limit, in_range(0.0, 90.0));
  else
    r.optional("integral_limit", g.integral_limit, nonnegative());
  r.optional("derivative_filter_tau", g.derivative_filter_tau, in_range(0.0, 10.0));
  r.finish();
}

}  // namespace

void load_guidance_params(ConfigReader r, GuidanceParams& p) {
  r.optional("approach_speed_max", p.approach_speed_max, in_range(1e-3, 10.0));
  r.optional("delta", p.delta, in_range(1e-3, 1000.0));
  r.optional("kappa_i", p.kappa_i, in_range(0.0, 1.0));
  optional_deg(r, "integral_limit_deg", p.integral_limit, in_range(0.0, 45.0));
  r.optional("integral_zone", p.integral_zone, in_range(1e-3, 1e4));
  optional_deg(r, "pitch_limit_deg", p.pitch_limit, in_range(0.1, 45.0));
  r.optional("min_horizontal_speed", p.min_horizontal_speed, in_range(1e-9, 1.0));
  r.finish();
}

void load_autopilot_gains(ConfigReader r, AutopilotGains& g) {
  load_pid(r.optional_section("speed"), g.speed, false);
  load_pid(r.optional_section("pitch"), g.pitch, true);
  load_pid(r.optional_section("heading"), g.heading, true);
  optional_deg(r, "fin_limit_deg", g.fin_limit, in_range(0.1, 45.0));
  r.optional("rpm_max", g.rpm_max, in_range(1.0, 1525.0));
  r.optional("speed_feedforward", g.speed_feedforward, in_range(0.0, 2000.0));
  r.optional("pitch_feedforward", g.pitch_feedforward, in_range(0.0, 100.0));
  r.optional("feedforward_speed_min", g.feedforward_speed_min, in_range(0.1, 5.0));
  r.finish();
}

void load_scripted_reference(ConfigReader r, ScriptedReferenceSpec& s) {
  r.optional_enum<ReferenceKind>("kind", s.kind,
                                 {{"line", ReferenceKind::line},
                                  {"turn", ReferenceKind::turn},
                                  {"dive", ReferenceKind::dive},
                                  {"lawnmower", ReferenceKind::lawnmower}});
  r.optional("start_time", s.start_time, nonnegative());
  r.optional("speed", s.speed, in_range(0.0, 5.0));
  const auto start_and_heading = [&] {
    r.optional("start", s.start);
    optional_deg(r, "heading_deg", s.heading, in_range(-360.0, 360.0));
  };
  switch (s.kind) {
    case ReferenceKind::line:
      start_and_heading();
      break;
    case ReferenceKind::turn: {
      r.optional("radius", s.radius, in_range(0.1, 1e5));
      r.optional_enum<TurnDirection>("direction", s.direction,
                                     {{"starboard", TurnDirection::starboard}, {"port", TurnDirection::port}});
      if (r.has("centre")) {
        for (const char* key : {"start", "heading_deg"})
          if (r.has(key)) r.fail(key, "either start/heading_deg or centre/depth/start_bearing_deg", "both");
        Eigen::Vector2d centre;
        double depth = s.start.z(), bearing_deg = 0.0;
        r.required("centre", centre);
        r.optional("depth", depth, in_range(0.0, 1e4));
        r.optional("start_bearing_deg", bearing_deg, in_range(-360.0, 360.0));
        turn_from_centre(s, centre, depth, deg_to_rad(bearing_deg));
      } else {
        for (const char* key : {"depth", "start_bearing_deg"})
          if (r.has(key)) r.fail(key, "a key used only with centre", "it without centre");
        start_and_heading();
      }
      break;
    }
    case ReferenceKind::dive:
      start_and_heading();
      optional_deg(r, "pitch_deg", s.pitch, in_range(-45.0, 45.0));
      r.optional("depth_min", s.depth_min, in_range(0.0, 1e4));
      r.optional("depth_max", s.depth_max, in_range(0.0, 1e4));
      r.optional("yoyo", s.yoyo);
      if (s.depth_max < s.depth_min)
        r.fail("depth_max", "a depth >= depth_min (" + std::to_string(s.depth_min) + ")",
               "'" + std::to_string(s.depth_max) + "'");
      if (s.start.z() < s.depth_min || s.start.z() > s.depth_max)
        r.fail("start", "a start depth within [depth_min, depth_max]", "z = " + std::to_string(s.start.z()));
      if (s.yoyo && (s.pitch == 0.0 || s.depth_max == s.depth_min))
        r.fail("yoyo", "true only with pitch_deg != 0 and depth_max > depth_min", "'true'");
      break;
    case ReferenceKind::lawnmower:
      r.optional("box_min", s.box_min);
      r.optional("box_max", s.box_max);
      r.optional("spacing", s.spacing, in_range(0.1, 1e5));
      r.optional("legs", s.legs, floe::core::int_at_least(0));
      r.optional_enum<LawnmowerAxis>("along", s.along, {{"north", LawnmowerAxis::north}, {"east", LawnmowerAxis::east}});
      r.optional("depth", s.depth, in_range(0.0, 1e4));
      if (!(s.box_max.array() > s.box_min.array()).all())
        r.fail("box_max", "a corner above box_min in x and y", "a box of no area");
      break;
  }
  // Remaining geometric consistency (legs that do not fit, ...): the
  // constructor knows it; report it against this block.
  try {
    ScriptedReference check(s);
  } catch (const std::invalid_argument& e) {
    r.fail("kind", "a consistent scripted reference", std::string(e.what()));
  }
  r.finish();
}

void load_reference_config(ConfigReader r, ReferenceConfig& c) {
  r.optional_enum<ReferenceSource>("source", c.source,
                                   {{"scripted", ReferenceSource::scripted}, {"planner", ReferenceSource::planner}});
  if (c.source == ReferenceSource::scripted || r.has("scripted"))
    load_scripted_reference(r.optional_section("scripted"), c.scripted);
  r.finish();
}

void load_failsafe_config(ConfigReader r, FailsafeConfig& c) {
  r.optional("reference_max_age", c.reference_max_age, in_range(0.01, 3600.0));
  r.optional("ice_max_age", c.ice_max_age, in_range(0.01, 3600.0));
  r.optional("startup_grace", c.startup_grace, in_range(0.0, 1e7));
  r.optional("handback_time", c.handback_time, in_range(0.1, 600.0));
  r.optional("follow_horizon", c.follow_horizon);
  FailsafeSettings& s = c.settings;
  r.optional("speed", s.speed, in_range(0.1, 3.0));
  r.optional("loiter_radius", s.loiter_radius, in_range(1.0, 1e4));
  r.optional("ice_clearance", s.ice_clearance, in_range(0.0, 1000.0));
  r.optional("ice_margin", s.ice_margin, in_range(0.0, 1000.0));
  r.optional("surface_margin", s.surface_margin, in_range(0.0, 1000.0));
  r.optional("floor_margin", s.floor_margin, in_range(0.0, 1000.0));
  r.optional("box_margin", s.box_margin, in_range(0.0, 1e4));
  r.optional("ridge_margin", s.ridge_margin, in_range(0.0, 1e4));
  r.optional("vertical_speed", s.vertical_speed, in_range(0.01, 2.0));
  optional_deg(r, "max_heading_error_deg", s.max_heading_error, in_range(0.5, 45.0));
  r.optional("turn_radius", s.turn_radius, in_range(1.0, 1e4));
  r.optional("convergence_gain", s.convergence_gain, in_range(1e-4, 10.0));
  r.optional("centre_spacing", s.centre_spacing, in_range(1.0, 1e4));
  r.finish();
}

void load_control_config(ConfigReader r, ControlConfig& c) {
  r.optional("rate", c.rate, positive());
  r.optional("state_max_age", c.state_max_age, in_range(0.01, 3600.0));
  load_failsafe_config(r.optional_section("failsafe"), c.failsafe);
  load_guidance_params(r.optional_section("guidance"), c.guidance);
  load_autopilot_gains(r.optional_section("autopilot"), c.autopilot);
  load_reference_config(r.optional_section("reference"), c.reference);
  r.finish();
}

}  // namespace floe::control
