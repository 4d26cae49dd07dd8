// floe vehicle envelope: the REMUS-100 maneuvering envelope, open loop
// (floe::vehicle::open_loop_envelope) and closed loop through floe-control's
// guidance and autopilot (floe::control::closed_loop_envelope), and the
// planner bounds that follow from it. Dispatched from cmd_vehicle.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "floe/control/config.hpp"
#include "floe/control/envelope.hpp"
#include "floe/core/angles.hpp"
#include "floe/core/args.hpp"
#include "floe/core/config.hpp"
#include "floe/core/json.hpp"
#include "floe/vehicle/config.hpp"
#include "floe/vehicle/envelope.hpp"

namespace floe::app {

namespace {

using floe::core::deg_to_rad;
using floe::core::InputError;
using floe::core::JsonWriter;
using floe::core::rad_to_deg;
using floe::core::UsageError;
namespace fc = floe::control;
namespace fv = floe::vehicle;

const char* const kUsage =
    "floe vehicle envelope [--config RUN.yaml] [--out F.json] [--speed U | --speed LO,HI] [--margin M] "
    "[--speeds U1,U2,...] [--rudders-deg D1,D2,...]";
const char* const kHelp =
    "\n"
    "Flies the REMUS-100 model (CVODE, as floe-sim) through steady turns, pitch steps, pitch-rate\n"
    "ramps, a turn entry and a dive yo-yo, open loop and closed loop through the guidance and\n"
    "autopilot floe-control runs, and derives planner bounds from the result (margin M):\n"
    "  r     = +-M * steady full-rudder yaw rate at the lowest planned speed, speed held\n"
    "  q     = +-M * fastest pitch ramp between the theta bounds without stern saturation\n"
    "  theta = +-min(control.guidance.pitch_limit_deg, M * steady pitch the stern planes hold)\n"
    "  u     = [lowest speed at which M * that pitch still reaches the theta bound,\n"
    "           straight speed at M * rpm_max]\n"
    "Prints a table on stdout; --out writes every number as JSON. Takes a few seconds of one core.\n"
    "\n"
    "--config F       a floe run config: its vehicle block (integrator; the envelope is flown in\n"
    "                 still water from straight, level flight, so initial and current are not\n"
    "                 used) and control block (rate, guidance, autopilot). Default: the built-in\n"
    "                 vehicle integrator (bdf, 1e-8) and the tuned control defaults at 20 Hz.\n"
    "--out F          write the JSON to F.\n"
    "--speed U|LO,HI  planned speed (range) in m/s (default 2, the planner's u bound of\n"
    "                 config/under_ice.yaml); the bounds are taken at LO.\n"
    "--margin M       in (0, 1], default 0.8.\n"
    "--speeds LIST    speed grid in m/s (default 1,1.25,...,2.5), each below the ~2.55 m/s the\n"
    "                 model reaches at 1525 rpm.\n"
    "--rudders-deg L  open-loop rudder angles in deg, each in (0, 15] (default 5,10,15).\n";

std::vector<double> parse_list(const std::string& name, const std::string& text) {
  std::vector<double> values;
  std::stringstream ss(text);
  for (std::string cell; std::getline(ss, cell, ',');) {
    try {
      std::size_t used = 0;
      const double v = std::stod(cell, &used);
      if (used != cell.size() || !std::isfinite(v)) throw std::invalid_argument("");
      values.push_back(v);
    } catch (const std::exception&) {
      throw UsageError(name + ": expected comma-separated numbers, got '" + text + "'");
    }
  }
  if (values.empty()) throw UsageError(name + ": expected comma-separated numbers, got '" + text + "'");
  return values;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void write_fit(JsonWriter& w, const std::string& name, const fv::FirstOrderFit& f) {
  w.key(name).begin_object();
  w.field("valid", f.valid).field("time_constant_s", f.time_constant).field("dead_time_s", f.dead_time);
  w.field("rise_63_s", f.rise_63).field("samples", f.samples);
  w.end_object();
}

std::string to_json(const fv::OpenLoopEnvelope& open, const fc::ClosedLoopEnvelope& closed,
                    const fc::ClosedLoopOptions& o, const fv::IntegratorOptions& integrator) {
  JsonWriter w(true);
  w.begin_object();
  w.field("model", "REMUS-100 (shared/spec/remus100.md), still water");
  w.key("settings").begin_object();
  w.field("margin", o.margin).field("planned_speed", std::vector<double>{o.planned_speed_lo, o.planned_speed_hi});
  w.field("control_rate_hz", o.rate);
  w.field("integrator", integrator.method == fv::IntegratorOptions::Method::Bdf ? "bdf" : "adams");
  w.field("rtol", integrator.rtol).field("atol", integrator.atol);
  w.end_object();

  w.key("open_loop").begin_object();
  w.key("turns").begin_array();
  for (const auto& p : open.turns) {
    w.begin_object();
    w.field("rpm", p.rpm).field("rudder_deg", rad_to_deg(p.rudder)).field("straight_speed", p.straight_speed);
    w.field("speed", p.speed).field("yaw_rate_deg_s", rad_to_deg(p.yaw_rate)).field("radius_m", p.radius);
    w.field("sway", p.sway).field("roll_deg", rad_to_deg(p.roll));
    write_fit(w, "yaw_rate_fit", p.yaw_rate_fit);
    w.end_object();
  }
  w.end_array();
  w.key("pitch").begin_array();
  for (const auto& p : open.pitch) {
    w.begin_object();
    w.field("rpm", p.rpm).field("stern_deg", rad_to_deg(p.stern)).field("straight_speed", p.straight_speed);
    w.field("speed", p.speed).field("pitch_deg", rad_to_deg(p.pitch)).field("depth_rate", p.depth_rate);
    write_fit(w, "pitch_fit", p.pitch_fit);
    w.end_object();
  }
  w.end_array();
  w.end_object();

  const auto limits = [&](const fc::SpeedLimits& p) {
    w.begin_object();
    w.field("speed", p.speed).field("max_yaw_rate_deg_s", rad_to_deg(p.max_yaw_rate)).field("min_radius_m", p.min_radius);
    w.field("turn_speed", p.turn_speed).field("turn_rpm", p.turn_rpm).field("max_pitch_deg", rad_to_deg(p.max_pitch));
    w.field("pitch_fin_limited", p.pitch_fin_limited);
    w.end_object();
  };
  w.key("closed_loop").begin_object();
  w.key("speeds").begin_array();
  for (const auto& p : closed.speeds) limits(p);
  w.end_array();
  w.key("planned");
  limits(closed.planned);
  const auto& pr = closed.pitch_rate;
  w.key("pitch_rate").begin_object();
  w.field("speed", pr.speed).field("pitch_bound_deg", rad_to_deg(pr.pitch_bound));
  w.field("q_unsaturated_deg_s", rad_to_deg(pr.q_unsaturated)).field("q_test_deg_s", rad_to_deg(pr.q_test));
  write_fit(w, "pitch_rate_fit", pr.fit);
  w.field("lag_deg", rad_to_deg(pr.lag)).field("lag_s", pr.lag_s).field("max_stern_deg", rad_to_deg(pr.max_stern));
  w.end_object();
  const auto& t = closed.turn;
  w.key("turn_tracking").begin_object();
  w.field("speed", t.speed).field("radius_m", t.radius).field("yaw_rate_deg_s", rad_to_deg(t.yaw_rate));
  write_fit(w, "yaw_rate_fit", t.fit);
  w.field("rms_error_m", t.rms_error).field("max_error_m", t.max_error).field("along_lag_m", t.along_lag);
  w.field("lag_s", t.lag_s).field("cross_offset_m", t.cross_offset).field("max_rudder_deg", rad_to_deg(t.max_rudder));
  w.field("rudder_saturated_share", t.rudder_saturated).field("stern_sign_changes_per_min", t.stern_sign_changes_per_min);
  w.end_object();
  const auto& y = closed.yoyo;
  w.key("yoyo").begin_object();
  w.field("speed", y.speed).field("pitch_deg", rad_to_deg(y.pitch)).field("depth_rate", y.depth_rate);
  write_fit(w, "depth_rate_fit", y.fit);
  w.field("rms_error_m", y.rms_error).field("max_error_m", y.max_error);
  w.field("stern_sign_changes_per_min", y.stern_sign_changes_per_min).field("max_stern_deg", rad_to_deg(y.max_stern));
  w.end_object();
  w.end_object();

  const auto& b = closed.bounds;
  w.key("recommended_bounds").begin_object();
  w.field("margin", b.margin);
  w.field("q_deg", std::vector<double>{-rad_to_deg(b.q), rad_to_deg(b.q)});
  w.field("r_deg", std::vector<double>{-rad_to_deg(b.r), rad_to_deg(b.r)});
  w.field("theta_deg", std::vector<double>{-rad_to_deg(b.theta), rad_to_deg(b.theta)});
  w.field("u_feasible", std::vector<double>{b.u_min, b.u_max});
  w.field("theta_from_guidance_limit", b.theta_from_guidance);
  w.end_object();
  w.end_object();
  return w.str() + "\n";
}

void print_table(const fv::OpenLoopEnvelope& open, const fc::ClosedLoopEnvelope& closed,
                 const fc::ClosedLoopOptions& o) {
  std::printf("REMUS-100 envelope: still water, control %.0f Hz, margin %.2f, planned speed %.2f-%.2f m/s\n\n", o.rate,
              o.margin, o.planned_speed_lo, o.planned_speed_hi);
  std::printf("open loop, steady turns at fixed rpm (time constant: first-order fit of r after the rudder step)\n");
  std::printf("  U0 m/s    rpm  rudder deg |  U m/s  r deg/s  radius m  tau_r s  delay s\n");
  for (const auto& p : open.turns)
    std::printf("  %6.2f %6.0f %10.1f | %6.3f %8.3f %9.1f %8.2f %8.2f\n", p.straight_speed, p.rpm, rad_to_deg(p.rudder),
                p.speed, rad_to_deg(p.yaw_rate), p.radius, p.yaw_rate_fit.time_constant, p.yaw_rate_fit.dead_time);
  std::printf("\nopen loop, stern steps (+ nose down)\n");
  std::printf("  U0 m/s  stern deg | theta deg  dz/dt m/s  tau_theta s\n");
  for (const auto& p : open.pitch)
    std::printf("  %6.2f %9.1f | %9.2f %10.3f %11.2f\n", p.straight_speed, rad_to_deg(p.stern), rad_to_deg(p.pitch),
                p.depth_rate, p.pitch_fit.time_constant);
  std::printf("\nclosed loop (autopilot, speed held): full rudder, stern planes at the limit\n");
  std::printf("  U m/s | r_max deg/s  R_min m  rpm | theta_max deg\n");
  for (const auto& p : closed.speeds)
    std::printf("  %5.2f | %11.3f %8.1f %5.0f | %8.1f%s\n", p.speed, rad_to_deg(p.max_yaw_rate), p.min_radius,
                p.turn_rpm, rad_to_deg(p.max_pitch), p.pitch_fin_limited ? "" : " (probe, fins not at limit)");
  const auto& pr = closed.pitch_rate;
  std::printf("\npitch-rate ramps at %.2f m/s between +-%.1f deg: stern saturates above %.2f deg/s;\n", pr.speed,
              rad_to_deg(pr.pitch_bound), rad_to_deg(pr.q_unsaturated));
  std::printf("  at %.2f deg/s: tau_q %.2f s (delay %.2f s), theta lags %.2f deg (%.2f s), max stern %.1f deg\n",
              rad_to_deg(pr.q_test), pr.fit.time_constant, pr.fit.dead_time, rad_to_deg(pr.lag), pr.lag_s,
              rad_to_deg(pr.max_stern));
  const auto& t = closed.turn;
  std::printf("turn entry (guidance + autopilot) at %.2f m/s, R %.1f m (%.2f deg/s): tau_r %.2f s (delay %.2f s);\n",
              t.speed, t.radius, rad_to_deg(t.yaw_rate), t.fit.time_constant, t.fit.dead_time);
  std::printf("  steady error rms %.2f m, max %.2f m; %.2f m behind (%.2f s), %.2f m outside; rudder max %.1f deg, "
              "saturated %.1f %%; stern %.1f sign changes/min\n",
              t.rms_error, t.max_error, t.along_lag, t.lag_s, t.cross_offset, rad_to_deg(t.max_rudder),
              100 * t.rudder_saturated, t.stern_sign_changes_per_min);
  const auto& y = closed.yoyo;
  std::printf("yo-yo (guidance + autopilot) at %.2f m/s, +-%.1f deg (%.2f m/s vertical): tau_dz %.2f s; error rms %.2f m, "
              "max %.2f m; stern %.1f sign changes/min, max %.1f deg\n",
              y.speed, rad_to_deg(y.pitch), y.depth_rate, y.fit.time_constant, y.rms_error, y.max_error,
              y.stern_sign_changes_per_min, rad_to_deg(y.max_stern));
  const auto& b = closed.bounds;
  double lowest = closed.planned.speed;
  for (const auto& p : closed.speeds) lowest = std::min(lowest, p.speed);
  std::printf("\nrecommended planner bounds (margin %.2f):\n", b.margin);
  std::printf("  --set planner.bounds.q_deg=[%.2f,%.2f] --set planner.bounds.r_deg=[%.2f,%.2f] "
              "--set planner.bounds.theta_deg=[%.1f,%.1f]\n",
              -rad_to_deg(b.q), rad_to_deg(b.q), -rad_to_deg(b.r), rad_to_deg(b.r), -rad_to_deg(b.theta),
              rad_to_deg(b.theta));
  std::printf("  theta bound from %s; u within [%.2f%s, %.2f] m/s keeps the theta bound and %.0f %% rpm headroom\n",
              b.theta_from_guidance ? "the guidance pitch limit" : "the stern-plane authority", b.u_min,
              b.u_min <= lowest ? " (the lowest speed flown)" : "", b.u_max, 100 * (1 - b.margin));
  if (o.planned_speed_lo < b.u_min || o.planned_speed_hi > b.u_max)
    std::printf("  warning: the planned speeds %.2f-%.2f m/s leave that range\n", o.planned_speed_lo,
                o.planned_speed_hi);
}

}  // namespace

int run_vehicle_envelope(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kUsage);
  if (args.help_requested()) {
    std::cout << "usage: " << kUsage << "\n" << kHelp;
    return 0;
  }
  fv::VehicleConfig vehicle;
  fc::ControlConfig control;
  fc::ClosedLoopOptions closed_options;
  fv::OpenLoopOptions open_options;
  const auto config_path = args.option("--config");
  const auto out_path = args.option("--out");
  const auto speed = args.option("--speed");
  const double margin = args.number("--margin", closed_options.margin);
  const auto speeds = args.option("--speeds");
  const auto rudders = args.option("--rudders-deg");
  args.positionals(0, 0);

  if (config_path) {
    const auto doc = floe::core::ConfigDocument::load_file(*config_path);
    fv::load_vehicle_config(doc.reader().optional_section("vehicle"), vehicle);
    floe::core::ConfigReader r = doc.reader().optional_section("control");
    fc::load_control_config(r, control);
    if (!(control.rate >= 1.0 && control.rate <= 1000.0))
      r.fail("rate", "a number in [1, 1000] (the envelope's closed-loop rate)", number_text(control.rate));
    closed_options.rate = control.rate;
  }
  const fv::Remus100 model(vehicle.params);  // still water
  const double reach = fv::speed_for_rpm(model, model.parameters().rpm_max);
  const auto check_speed = [&](const std::string& name, double v) {
    if (!(v > 0.0 && v < reach))
      throw UsageError(name + ": expected speeds in (0, " + number_text(reach) + ") m/s, got " + number_text(v));
  };
  if (!(margin > 0.0 && margin <= 1.0)) throw UsageError("--margin: expected a number in (0, 1], got " + number_text(margin));
  closed_options.margin = margin;
  if (speed) {
    const std::vector<double> s = parse_list("--speed", *speed);
    if (s.size() > 2) throw UsageError("--speed: expected U or LO,HI, got " + std::to_string(s.size()) + " numbers");
    for (double v : s) check_speed("--speed", v);
    closed_options.planned_speed_lo = s.front();
    closed_options.planned_speed_hi = s.back();
    if (s.back() < s.front()) throw UsageError("--speed: expected LO <= HI, got '" + *speed + "'");
  }
  if (speeds) {
    open_options.speeds = parse_list("--speeds", *speeds);
    for (double v : open_options.speeds) check_speed("--speeds", v);
    closed_options.speeds = open_options.speeds;
  }
  if (rudders) {
    const std::vector<double> d = parse_list("--rudders-deg", *rudders);
    open_options.rudders.clear();
    for (double v : d) {
      if (!(v > 0.0 && v <= rad_to_deg(model.parameters().rudder_max) + 1e-9))
        throw UsageError("--rudders-deg: expected angles in (0, 15] deg, got " + number_text(v));
      open_options.rudders.push_back(deg_to_rad(v));
    }
  }
  // Open the output before the minutes of simulation, so a bad path fails first.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, &std::fclose);
  if (out_path) {
    file.reset(std::fopen(out_path->c_str(), "w"));
    if (!file) throw InputError(*out_path + ": cannot write the file");
  }

  fv::OpenLoopEnvelope open;
  fc::ClosedLoopEnvelope closed;
  try {
    open = fv::open_loop_envelope(model, vehicle.integrator, open_options);
    closed = fc::closed_loop_envelope(model, vehicle.integrator, control.guidance, control.autopilot, closed_options);
  } catch (const std::exception& e) {
    if (file) {
      file.reset();
      std::remove(out_path->c_str());  // no empty JSON left behind
    }
    if (dynamic_cast<const std::invalid_argument*>(&e)) throw InputError(std::string("floe vehicle envelope: ") + e.what());
    throw;
  }
  print_table(open, closed, closed_options);
  if (file) {
    const std::string json = to_json(open, closed, closed_options, vehicle.integrator);
    if (std::fputs(json.c_str(), file.get()) < 0 || std::fflush(file.get()) != 0)
      throw InputError(*out_path + ": write failed");
  }
  return std::fflush(stdout) == 0 ? 0 : 1;
}

}  // namespace floe::app
