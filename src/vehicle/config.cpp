#include "floe/vehicle/config.hpp"

#include <array>
#include <cmath>

namespace floe::vehicle {

using floe::core::Check;
using floe::core::ConfigReader;
using floe::core::deg_to_rad;
using floe::core::rad_to_deg;

VehicleState default_initial_state() {
  VehicleState x = VehicleState::Zero();
  x[kZ] = 10.0;
  return x;
}

namespace {

template <std::size_t N>
Check<std::array<double, N>> each_within(double limit, const std::string& what) {
  return {"a sequence of " + std::to_string(N) + " " + what,
          [limit](const std::array<double, N>& v) {
            for (double x : v)
              if (!(std::abs(x) <= limit)) return false;
            return true;
          }};
}

void load_initial(ConfigReader r, const Remus100Parameters& params, VehicleState& x) {
  std::array<double, 3> position{x[kX], x[kY], x[kZ]};
  r.optional("position", position);
  std::array<double, 3> attitude{rad_to_deg(x[kPhi]), rad_to_deg(x[kTheta]), rad_to_deg(x[kPsi])};
  // The Euler-rate matrix is singular at pitch +-90 deg.
  r.optional("attitude_deg", attitude,
             Check<std::array<double, 3>>{"[roll, pitch, yaw] in degrees with |roll| <= 180, |pitch| < 90, |yaw| <= 360",
                                          [](const std::array<double, 3>& a) {
                                            return std::abs(a[0]) <= 180.0 && std::abs(a[1]) < 90.0 &&
                                                   std::abs(a[2]) <= 360.0;
                                          }});
  std::array<double, 6> velocity{};
  for (int i = 0; i < 6; ++i) velocity[static_cast<std::size_t>(i)] = x[kU + i];
  r.optional("velocity", velocity, each_within<6>(10.0, "numbers in [-10, 10] (m/s, rad/s)"));
  // Absent keys keep x exactly (no degree round trip).
  if (r.has("position"))
    for (int i = 0; i < 3; ++i) x[kX + i] = position[static_cast<std::size_t>(i)];
  if (r.has("attitude_deg"))
    for (int i = 0; i < 3; ++i) x[kPhi + i] = deg_to_rad(attitude[static_cast<std::size_t>(i)]);
  if (r.has("velocity"))
    for (int i = 0; i < 6; ++i) x[kU + i] = velocity[static_cast<std::size_t>(i)];

  ConfigReader a = r.optional_section("actuators");
  const double fin_deg = rad_to_deg(params.rudder_max), stern_deg = rad_to_deg(params.stern_max);
  double rudder = rad_to_deg(x[kDeltaR]), stern = rad_to_deg(x[kDeltaS]), rpm = x[kRpm];
  a.optional("rudder_deg", rudder, floe::core::in_range(-fin_deg, fin_deg));
  a.optional("stern_deg", stern, floe::core::in_range(-stern_deg, stern_deg));
  a.optional("rpm", rpm, floe::core::in_range(-params.rpm_max, params.rpm_max));
  a.finish();
  if (a.has("rudder_deg")) x[kDeltaR] = deg_to_rad(rudder);
  if (a.has("stern_deg")) x[kDeltaS] = deg_to_rad(stern);
  x[kRpm] = rpm;
  r.finish();
}

void load_integrator(ConfigReader r, IntegratorOptions& o) {
  using Method = IntegratorOptions::Method;
  r.optional_enum("method", o.method, std::vector<std::pair<std::string, Method>>{{"bdf", Method::Bdf}, {"adams", Method::Adams}});
  r.optional("rtol", o.rtol, floe::core::in_range(1e-14, 1e-2));
  r.optional("atol", o.atol, floe::core::in_range(1e-14, 1.0));
  std::int64_t max_steps = o.max_steps;
  r.optional("max_steps", max_steps, floe::core::int64_at_least(1));
  o.max_steps = static_cast<long>(max_steps);
  r.optional("max_step", o.max_step, floe::core::nonnegative());
  r.finish();
}

void load_current(ConfigReader r, OceanCurrent& c) {
  r.optional("speed", c.speed, floe::core::in_range(0.0, 3.0));
  double direction_deg = rad_to_deg(c.direction);
  r.optional("direction_deg", direction_deg, floe::core::in_range(-360.0, 360.0));
  if (r.has("direction_deg")) c.direction = deg_to_rad(direction_deg);
  r.finish();
}

}  // namespace

void load_vehicle_config(ConfigReader r, VehicleConfig& out) {
  load_initial(r.optional_section("initial"), out.params, out.initial);
  load_integrator(r.optional_section("integrator"), out.integrator);
  load_current(r.optional_section("current"), out.current);
  r.finish();
}

}  // namespace floe::vehicle
