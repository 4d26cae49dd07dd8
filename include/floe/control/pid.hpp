// Discrete PID with derivative on the measurement, conditional-integration
// anti-windup and output saturation.
//
// For error e = r − y (wrapped to (−π, π] for angle loops), measured rate ẏ and
// an optional feedforward f (all in the loop's own units):
//
//   ẏ_f  ← ẏ_f + dt/(τ_d + dt)·(ẏ − ẏ_f)      first-order filter of the rate (τ_d = 0: none)
//   I    ← clamp(I + k_i·e·dt, ±I_max)         integral, kept in OUTPUT units
//   v    =  f + k_p·e + I − k_d·ẏ_f             unsaturated output
//   u    =  clamp(v, [u_min, u_max])
//
// Derivative on the measurement: −k_d·ẏ equals k_d·ė for a constant setpoint
// and gives no kick when the setpoint steps.
// Anti-windup (conditional integration): the integral step is discarded when
// it would leave v beyond a limit and the error pushes further that way. The
// integral therefore never grows while the output is saturated in the error's
// direction, and recovery after a long saturation is not delayed by windup.
// dt <= 0 is tolerated (a repeated tick): nothing integrates, the filter holds.
#pragma once

#include <limits>

namespace floe::control {

struct PidGains {
  double kp = 0.0;  // proportional gain (output units per error unit)
  double ki = 0.0;  // integral gain (output units per error unit per s)
  double kd = 0.0;  // derivative gain on the measured rate (output units per (error unit/s))
  double output_min = -std::numeric_limits<double>::infinity();
  double output_max = std::numeric_limits<double>::infinity();
  double integral_limit = std::numeric_limits<double>::infinity();  // |I| ≤ this, output units
  double derivative_filter_tau = 0.0;                                // τ_d (s), 0: unfiltered
};

enum class ErrorWrap {
  none,   // linear quantity
  angle,  // error and measurement differences wrapped to (−π, π]
};

class Pid {
 public:
  // The parts of the last output, for logging.
  struct Terms {
    double feedforward = 0.0;
    double proportional = 0.0;
    double integral = 0.0;
    double derivative = 0.0;
    double unsaturated = 0.0;
    double output = 0.0;
  };

  // Throws std::invalid_argument when output_min > output_max, a gain, the
  // integral limit or τ_d is negative, or any value is NaN.
  explicit Pid(const PidGains& gains = {}, ErrorWrap wrap = ErrorWrap::none);

  // error = setpoint − measurement; measurement_rate = dy/dt of the measured
  // quantity (e.g. q for pitch); dt in s.
  double update(double error, double measurement_rate, double dt, double feedforward = 0.0);

  // As update(), with the rate taken as the backward difference of the
  // measurement (0 on the first call after construction / reset()).
  double update_from_measurement(double setpoint, double measurement, double dt, double feedforward = 0.0);

  // Sets the integral (output units; default 0) and forgets the rate history.
  void reset(double integral = 0.0);

  double integral() const { return integral_; }
  const Terms& terms() const { return terms_; }
  bool saturated() const { return terms_.output != terms_.unsaturated; }
  const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  ErrorWrap wrap_;
  double integral_ = 0.0;
  double rate_filtered_ = 0.0;
  bool have_rate_ = false;
  double last_measurement_ = 0.0;
  bool have_measurement_ = false;
  Terms terms_;
};

}  // namespace floe::control
