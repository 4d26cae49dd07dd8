// YAML blocks for the planners' settings (strict: unknown keys, wrong types
// and out-of-range values are ConfigErrors naming the key). Every key is
// optional; absent keys keep the struct's default.
//
// solver block (SolverOptions):
//   tol: 1e-6                # Ipopt tol (> 0)
//   max_iter: 500            # Ipopt max_iter (>= 0); the lockstep bound of a solve
//   constr_viol_tol: 1e-8    # Ipopt constr_viol_tol (> 0)
//   bound_relax_factor: 0    # Ipopt bound_relax_factor (>= 0; 0 keeps plans inside the bounds)
//   max_cpu_time_s: 0        # s of CPU per solve, 0 = none (Ipopt max_cpu_time)
//   max_wall_time_s: 0       # s of wall time per solve, 0 = none (needs the caller's clock)
//   hessian: exact           # exact | lbfgs
//   mu_strategy: monotone    # monotone | adaptive
//   linear_solver: frontal   # frontal | mumps
//   print_level: 0           # Ipopt print_level 0..12
//   gp_threads: 1            # threads per GP evaluation of one solve (1..64; same answers)
//   warm_mu_init: 1e-7       # Ipopt mu_init of a primal-dual warm start (> 0)
//   warm_bound_push: 1e-3    # Ipopt warm_start_{bound,slack_bound}_{push,frac} of a warm start (> 0)
//   warm_mult_bound_push: 1e-3  # Ipopt warm_start_mult_bound_push of a warm start (> 0)
//   ipopt: {key: value}      # extra Ipopt options, applied last
// ltp block (LtpPlannerSettings): guesses (8, >= 1), warm_start (primal; off | primal | primal_dual),
//   alternatives_per_call (0 = all, >= 0), alternatives_every (1, >= 1), threads (1, 1..64), feasibility_tol (1e-6, >= 0), fallback {...}
// stp block (StpPlannerSettings): feasibility_tol, certify_reference (true), ice_recovery,
//   warm_start (off; off | primal | primal_dual), fallback {...}
// fallback block (FallbackSettings): depth_margin_m (2), clearance_margin_m (5),
//   lookahead_time_s (20), all >= 0
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/planning/ltp_session.hpp"
#include "floe/planning/planners.hpp"
#include "floe/planning/solver.hpp"
#include "floe/planning/stp_tracker.hpp"

namespace floe::planning {

// The `ltp:` block of a run file (floe-ltp), read by load_ltp_config alone.
// Each YAML key is the field's name; the planner settings' keys sit at the
// block's top level (guesses, warm_start, ...), the solver's under `solver`.
struct LtpConfig {
  double rate = 0.5;           // Hz, > 0: T_ltp = 1 / rate, also the plan's step length
  int steps = 20;              // N_ltp, 1..1000
  LtpWeightSchedule weights;   // objective: paper | bloom; level (hotspot level, Bloom);
                               // weights: {variance >= 0, mean_gain >= 0, mean_exponent 0..5,
                               //           level_set >= 0 (Bloom), input [3],
                               //           input_rate [3] >= 0 (diag S; 0: off, the paper)}
  double latency = 0.0;        // s, 0..100: a plan posed at t is valid from t + latency (lockstep)
  // 0..19: realtime, floe-ltp raises its niceness to this before it starts a
  // thread, so that the deadline-bound processes of the same session (sim,
  // control and stp at 5-20 Hz) get the cores first; no privilege needed.
  // 0: as started.
  int nice = 0;
  LtpPlannerSettings planner;  // guesses, warm_start, alternatives_per_call, alternatives_every, threads,
                               // feasibility_tol, fallback
  SolverOptions solver;        // solver: {...}
  std::vector<std::int64_t> drop_gp_messages;  // faults.drop_gp_messages: GP_MODEL indices to ignore (tests)
  Horizon horizon() const { return Horizon{steps, 1.0 / rate}; }
};

// The `stp:` block (floe-stp), read by load_stp_config alone.
struct StpConfig {
  double rate = 5.0;                   // Hz, > 0: T_stp = 1 / rate, also the plan's step length
  int steps = 10;                      // N_stp, 1..1000
  std::array<double, 3> tracking{1.0, 1.0, 1.0};  // diag Gamma
  std::array<double, 3> input_rate{0.0, 0.0, 0.0};  // diag S of the input-rate penalty (>= 0; 0: off, the paper)
  double max_lead = 4.0;               // m, 0.5..1000: the lead rule's sphere
  double ltp_max_age = 0.0;            // s, >= 0: an LTP plan older than this is stale; 0: derived (tracker())
  // feasibility_tol, certify_reference, ice_recovery (on in the process; off in the library), fallback
  StpPlannerSettings planner = [] {
    StpPlannerSettings s;
    s.ice_recovery = true;
    return s;
  }();
  SolverOptions solver;                // solver: {...}
  // The tracker's settings. ltp_max_age 0 is derived from the LTP's block:
  // default_max_age(ltp.rate), three periods (6 s at 0.5 Hz). Not the plan's
  // whole reach: with a hung LTP, tracking the rest of a 40 s plan took the
  // vehicle 3.5 m out of the box at a face where the safe fallback (which
  // keeps clear of the bounds) did not.
  StpTrackerSettings tracker(const LtpConfig& ltp) const;
};

void load_solver_options(floe::core::ConfigReader reader, SolverOptions& options);
void load_fallback_settings(floe::core::ConfigReader reader, FallbackSettings& settings);
void load_ltp_planner_settings(floe::core::ConfigReader reader, LtpPlannerSettings& settings);
void load_stp_planner_settings(floe::core::ConfigReader reader, StpPlannerSettings& settings);
// Read every key of the block and finish() it (unknown keys are errors).
void load_ltp_config(floe::core::ConfigReader reader, LtpConfig& config);
void load_stp_config(floe::core::ConfigReader reader, StpConfig& config);

}  // namespace floe::planning
