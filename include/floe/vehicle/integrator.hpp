// CVODE (SUNDIALS 6.4) integration of the 15-state REMUS-100 model with a
// zero-order-hold actuator command.
//
// A step in the command is a discontinuity of the right-hand side; a multistep
// method must not step across it. set_command() with a CHANGED command marks
// one, and the next advance_to() re-initialises CVODE (CVodeReInit) at the
// current time, so the history restarts at order 1 there. advance_to() stops
// exactly at t (CVodeSetStopTime + CV_NORMAL), so every output is a true step
// end point, not dense-output interpolation (spec §10).
//
// Commands are clamped to the actuator limits (Remus100::clamp_command, spec
// §1): then the lagged actuator state never leaves the limits and the
// continuous-time model reproduces the source's clipped discrete update.
#pragma once

#include <memory>

#include "floe/core/vehicle_types.hpp"
#include "floe/vehicle/remus100.hpp"

namespace floe::vehicle {

struct IntegratorOptions {
  enum class Method { Bdf, Adams };
  // Bdf: BDF + Newton + dense LU (CVODE's difference-quotient Jacobian).
  // Adams: Adams-Moulton + fixed-point iteration (no Jacobian); ~2x faster
  // for this non-stiff model at mission tolerances (test/bench/vehicle).
  Method method = Method::Bdf;
  double rtol = 1e-8;           // relative tolerance
  double atol = 1e-8;           // absolute tolerance (all states; m, rad, m/s, rad/s, rpm)
  long max_steps = 100000;      // internal steps per advance_to() call
  double max_step = 0.0;        // s; 0: no limit
};

class VehicleIntegrator {
 public:
  struct Stats {
    long steps = 0;      // internal CVODE steps since construction / reset
    long rhs_evals = 0;  // right-hand-side evaluations, including those of the DQ Jacobian
    long reinits = 0;    // CVodeReInit calls for command changes
    long jac_evals = 0;  // Jacobian evaluations
  };

  // `model` must outlive the integrator. Throws std::invalid_argument on bad
  // options and std::runtime_error when CVODE cannot be set up.
  VehicleIntegrator(const Remus100& model, const IntegratorOptions& options, const VehicleState& initial, double t0_s);
  ~VehicleIntegrator();
  VehicleIntegrator(const VehicleIntegrator&) = delete;
  VehicleIntegrator& operator=(const VehicleIntegrator&) = delete;
  VehicleIntegrator(VehicleIntegrator&&) noexcept;
  VehicleIntegrator& operator=(VehicleIntegrator&&) noexcept;

  // Zero-order hold from the current time on (clamped to the limits).
  void set_command(const floe::core::ActuatorCommand& cmd);
  const floe::core::ActuatorCommand& command() const;

  // Integrates to exactly t_s (>= time()). std::invalid_argument when t_s <
  // time() or not finite; std::runtime_error with CVODE's flag name and message
  // when CVODE fails (the state is then left at the last time CVODE reached).
  void advance_to(double t_s);

  const VehicleState& state() const;
  floe::core::MotionState motion_state() const;
  double time() const;
  Stats stats() const;

  // Restarts from a new state and time (keeps the command; counters reset).
  void reset(const VehicleState& state, double t0_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floe::vehicle
