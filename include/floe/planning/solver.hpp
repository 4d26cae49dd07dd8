// One planner solve with Ipopt (MUMPS), and the honest answer of the spec:
// the returned inputs are Ipopt's inputs clamped to their bounds, `states`
// are those inputs re-simulated through the RK4 model from eta_0 (not
// Ipopt's state variables), and `objective` and `max_constraint_violation`
// are measured on them.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "floe/planning/model.hpp"
#include "floe/planning/problem.hpp"
#include "floe/planning/shooting_nlp.hpp"

namespace floe::planning {

enum class SolveStatus { Solved, Acceptable, Infeasible, IterationLimit, TimeLimit, Error };
const char* to_string(SolveStatus status);

enum class HessianMode { Exact, LimitedMemory };

// The Ipopt options of a primal-dual warm start (a solve given multipliers,
// NlpSolver::solve): Ipopt's warm_start_init_point yes, a small initial
// barrier parameter (a start near the previous optimum is near the central
// path of a small mu, and mu_init 0.1 would first drive it away), and the
// warm_start_* pushes that move the primal point and the bound multipliers
// into the interior by little. Cold solves keep the solver's own settings.
struct WarmStartSettings {
  double mu_init = 1e-7;          // Ipopt mu_init of a warm solve
  double bound_push = 1e-3;       // warm_start_bound_push, _bound_frac, _slack_bound_push, _slack_bound_frac
  double mult_bound_push = 1e-3;  // warm_start_mult_bound_push
};

struct SolverOptions {
  double tol = 1e-6;                 // Ipopt tol (spec default)
  int max_iter = 500;                // Ipopt max_iter (spec default); the lockstep bound
  // Ipopt's constr_viol_tol (its default is 1e-4): the answers are judged on
  // re-simulated states, so the defects must be tiny when Ipopt says solved.
  double constr_viol_tol = 1e-8;
  // Ipopt's bound_relax_factor (its default is 1e-8): Ipopt relaxes every
  // bound by this factor times max(1, |bound|) - 3e-6 m at x = 300 m - and
  // the re-simulated plan would inherit that violation. 0 keeps its iterates
  // inside the original bounds.
  double bound_relax_factor = 0.0;
  double max_cpu_time = 0.0;         // s of CPU per solve; 0: no limit (Ipopt's max_cpu_time)
  double max_wall_time = 0.0;        // s of wall time per solve; 0: no limit; needs `clock`
  HessianMode hessian = HessianMode::Exact;
  std::string mu_strategy = "monotone";  // Ipopt mu_strategy: monotone | adaptive
  // KKT solver: "frontal" (FrontalLdlt behind Ipopt's MA27 interface,
  // frontal_ldlt.hpp; ~10x faster on these small systems) or "mumps".
  std::string linear_solver = "frontal";
  int print_level = 0;
  // Threads that share each GP evaluation of one LTP solve (the caller plus
  // gp_threads - 1 helpers, floe::core::TaskTeam). Answers are bit-identical
  // for every value; more than 1 pays off only with cores to spare (a single
  // solve, not starts already solved in parallel) and a GP of >= 64 samples.
  int gp_threads = 1;
  WarmStartSettings warm;            // options of the solves given multipliers
  std::vector<std::pair<std::string, std::string>> ipopt;  // extra "key=value" options, applied last
  // Wall clock in seconds supplied by the caller (the library reads no clock):
  // used for solve_time_s and the wall-time limit. Empty: solve_time_s = 0.
  std::function<double()> clock;
};

// "key=value" -> {key, value}; InputError when there is no '='.
std::pair<std::string, std::string> parse_ipopt_option(const std::string& assignment);

// The multipliers of a horizon started `shift` steps later: step k takes the
// entries of step k + shift, the last `shift` steps repeat the last step's
// (the shifted plan's tail continues it). shift <= 0: unchanged.
Multipliers shift_multipliers(const Multipliers& duals, int shift, int steps, int ridges);

// The spec's answer.
struct Solution {
  SolveStatus status = SolveStatus::Error;
  double objective = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;
  InputMatrix inputs;        // nu_0 .. nu_{N-1}, within their bounds
  StateMatrix states;        // eta_1 .. eta_N re-simulated from `inputs`
  double max_constraint_violation = 0.0;
  std::string ipopt_status;  // Ipopt's own SolverReturn name, for logs
  bool warm = false;         // solved from given multipliers (a primal-dual warm start)
  Multipliers duals;         // Ipopt's multipliers at its last iterate (empty when none)
};

// A status with a usable plan: solved or acceptable AND the re-simulated
// plan violates nothing by more than `tolerance`.
bool is_feasible(const Solution& solution, double tolerance = 1e-6);

// Holds one configured IpoptApplication and reuses it for every solve.
class NlpSolver {
 public:
  explicit NlpSolver(SolverOptions options = {});
  ~NlpSolver();
  NlpSolver(const NlpSolver&) = delete;
  NlpSolver& operator=(const NlpSolver&) = delete;

  const SolverOptions& options() const { return options_; }

  // Solves from `initial_inputs` (3 x N; clamped to the input bounds, rolled
  // out through the model, states clamped to their bounds). With `duals`
  // that fit the problem (Multipliers::fits) the solve is a primal-dual warm
  // start (options().warm); otherwise, and with none, a cold start.
  Solution solve(const ShootingProblem& problem, const InputMatrix& initial_inputs,
                 const Multipliers* duals = nullptr);

  // Single-start solves of the spec: default guess, or `initial_inputs` when given.
  Solution solve(const LtpProblem& problem);
  Solution solve(const StpProblem& problem);

  // Runs Ipopt's derivative checker on `problem` from `initial_inputs`
  // (second order) and returns its report (the journal at print level 5).
  std::string derivative_check(const ShootingProblem& problem, const InputMatrix& initial_inputs,
                               double perturbation = 1e-8, double tolerance = 1e-4);

 private:
  struct Impl;
  SolverOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The starting point of a solve: inputs clamped, rolled out, states clamped.
void starting_point(const ShootingProblem& problem, const InputMatrix& initial_inputs, InputMatrix& inputs,
                    StateMatrix& states);

// The answer built from any inputs (honest re-simulation and measurements).
Solution evaluate_inputs(const ShootingProblem& problem, const InputMatrix& inputs, SolveStatus status);

// A tracking problem's objective (the STP's, no PositionCost) is >= 0 and 0
// exactly at its reference inputs: when those lie within their bounds and
// roll out violating nothing by more than `tolerance`, they are the optimum
// and no solver is needed. Returns that answer (status solved, 0 iterations,
// solve_time_s 0), or nothing when the reference is not feasible or the
// problem has a PositionCost.
std::optional<Solution> certified_reference(const ShootingProblem& problem, double tolerance = 1e-6);

}  // namespace floe::planning
