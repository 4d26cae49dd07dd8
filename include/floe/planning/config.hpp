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
//   ipopt: {key: value}      # extra Ipopt options, applied last
// ltp block (LtpPlannerSettings): guesses (8, >= 1), warm_start (true),
//   alternatives_per_call (0 = all, >= 0), alternatives_every (1, >= 1), threads (1, 1..64), feasibility_tol (1e-6, >= 0), fallback {...}
// stp block (StpPlannerSettings): feasibility_tol, certify_reference (true), fallback {...}
// fallback block (FallbackSettings): depth_margin_m (2), clearance_margin_m (5),
//   lookahead_time_s (20), all >= 0
#pragma once

#include "floe/core/config.hpp"
#include "floe/planning/planners.hpp"
#include "floe/planning/solver.hpp"

namespace floe::planning {

void load_solver_options(floe::core::ConfigReader reader, SolverOptions& options);
void load_fallback_settings(floe::core::ConfigReader reader, FallbackSettings& settings);
void load_ltp_planner_settings(floe::core::ConfigReader reader, LtpPlannerSettings& settings);
void load_stp_planner_settings(floe::core::ConfigReader reader, StpPlannerSettings& settings);

}  // namespace floe::planning
