// The `vehicle` block of a run YAML:
//
//   vehicle:
//     initial:
//       position: [0, 0, 10]            # NED x, y, z (m; z = depth)
//       attitude_deg: [0, 0, 0]         # roll, pitch, yaw (deg); |pitch| < 90
//       velocity: [0, 0, 0, 0, 0, 0]    # body u, v, w (m/s), p, q, r (rad/s)
//       actuators: {rudder_deg: 0, stern_deg: 0, rpm: 0}   # actual actuator states
//     integrator: {method: bdf, rtol: 1.0e-8, atol: 1.0e-8, max_steps: 100000, max_step: 0}
//     current: {speed: 0.0, direction_deg: 0.0}   # m/s; NED direction it flows toward
//
// Every key is optional (defaults as above: at rest at 10 m depth, zero
// current); unknown keys and out-of-range values are ConfigErrors. The
// physical constants of the model are fixed in code (Remus100Parameters).
#pragma once

#include "floe/core/config.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"

namespace floe::vehicle {

// At rest at z = 10 m, level, heading north, actuators at 0 (the reference runs' start).
VehicleState default_initial_state();

struct VehicleConfig {
  IntegratorOptions integrator;
  OceanCurrent current;
  Remus100Parameters params;
  VehicleState initial = default_initial_state();
};

// Fills `out` from the reader of the `vehicle` map itself (e.g.
// doc.section("vehicle")); keys absent keep out's values.
void load_vehicle_config(floe::core::ConfigReader r, VehicleConfig& out);

}  // namespace floe::vehicle
