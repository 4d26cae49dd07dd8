// Open-loop replay of a command table through the CVODE-integrated model
// (used by `floe vehicle replay` and the reference tests).
#pragma once

#include <vector>

#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"

namespace floe::vehicle {

// One command row: held from t up to (not including) the next row's t.
struct InputRow {
  double t = 0.0;           // s
  double rudder_rad = 0.0;  // delta_r,c, rad
  double stern_rad = 0.0;   // delta_s,c, rad
  double rpm = 0.0;         // n_c, rpm
};

// The full 15-state vector at one row time.
struct ReplayRow {
  double t = 0.0;  // s
  VehicleState state = VehicleState::Zero();
};

// Integrates from `initial` at inputs[0].t. Output i is the state at
// inputs[i].t BEFORE row i's command applies (output 0 is `initial`); each
// command steps exactly at its row time (a CVODE restart there when it
// changes). Row times must be finite and strictly increasing
// (std::invalid_argument naming the 0-based row otherwise); CVODE failures
// throw std::runtime_error.
std::vector<ReplayRow> replay(const Remus100& model, const IntegratorOptions& options, const VehicleState& initial,
                              const std::vector<InputRow>& inputs);

}  // namespace floe::vehicle
