#include "floe/planning/solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <IpSolveStatistics.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "floe/core/error.hpp"
#include "floe/core/input_text.hpp"
#include "floe/ipopt_support/frontal_ldlt.hpp"
#include "floe/ipopt_support/ipopt_timers.hpp"

namespace floe::planning {

namespace {

SolveStatus map_status(Ipopt::SolverReturn r) {
  switch (r) {
    case Ipopt::SUCCESS: return SolveStatus::Solved;
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return SolveStatus::Acceptable;
    // Ipopt cannot make progress: the point is as good as it gets for the
    // tolerances; is_feasible() still checks the re-simulated plan.
    case Ipopt::STOP_AT_TINY_STEP: return SolveStatus::Acceptable;
    case Ipopt::LOCAL_INFEASIBILITY: return SolveStatus::Infeasible;
    case Ipopt::MAXITER_EXCEEDED: return SolveStatus::IterationLimit;
    case Ipopt::CPUTIME_EXCEEDED: return SolveStatus::TimeLimit;
    case Ipopt::USER_REQUESTED_STOP: return SolveStatus::TimeLimit;  // only the wall-time callback stops
    default: return SolveStatus::Error;
  }
}

const char* solver_return_name(Ipopt::SolverReturn r) {
  switch (r) {
    case Ipopt::SUCCESS: return "SUCCESS";
    case Ipopt::MAXITER_EXCEEDED: return "MAXITER_EXCEEDED";
    case Ipopt::CPUTIME_EXCEEDED: return "CPUTIME_EXCEEDED";
    case Ipopt::STOP_AT_TINY_STEP: return "STOP_AT_TINY_STEP";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "STOP_AT_ACCEPTABLE_POINT";
    case Ipopt::LOCAL_INFEASIBILITY: return "LOCAL_INFEASIBILITY";
    case Ipopt::USER_REQUESTED_STOP: return "USER_REQUESTED_STOP";
    case Ipopt::FEASIBLE_POINT_FOUND: return "FEASIBLE_POINT_FOUND";
    case Ipopt::DIVERGING_ITERATES: return "DIVERGING_ITERATES";
    case Ipopt::RESTORATION_FAILURE: return "RESTORATION_FAILURE";
    case Ipopt::ERROR_IN_STEP_COMPUTATION: return "ERROR_IN_STEP_COMPUTATION";
    case Ipopt::INVALID_NUMBER_DETECTED: return "INVALID_NUMBER_DETECTED";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM: return "TOO_FEW_DEGREES_OF_FREEDOM";
    case Ipopt::INVALID_OPTION: return "INVALID_OPTION";
    case Ipopt::OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case Ipopt::INTERNAL_ERROR: return "INTERNAL_ERROR";
    default: return "UNASSIGNED";
  }
}

// Ipopt options are typed: a "key=value" from the command line is set by
// the option's registered type (unknown keys and unparsable values fail).
bool set_any_option(Ipopt::IpoptApplication& app, const std::string& key, const std::string& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = app.RegOptions()->GetOption(key);
  if (!Ipopt::IsValid(option)) return false;
  Ipopt::OptionsList& list = *app.Options();
  // Numbers decimal only, as everywhere in floe's input (core/input_text.hpp).
  switch (option->Type()) {
    case Ipopt::OT_Integer: {
      std::int64_t v = 0;
      return floe::core::parse_decimal_integer(value, v) && v >= std::numeric_limits<Ipopt::Index>::min() &&
             v <= std::numeric_limits<Ipopt::Index>::max() &&
             list.SetIntegerValue(key, static_cast<Ipopt::Index>(v), true, true);
    }
    case Ipopt::OT_Number: {
      double v = 0.0;
      return floe::core::parse_decimal(value, v) && list.SetNumericValue(key, v, true, true);
    }
    default:
      return list.SetStringValue(key, value, true, true);
  }
}

void apply_options(Ipopt::IpoptApplication& app, const SolverOptions& o) {
  Ipopt::OptionsList& list = *app.Options();
  list.SetStringValue("sb", "yes");
  list.SetIntegerValue("print_level", o.print_level);
  list.SetNumericValue("tol", o.tol);
  list.SetIntegerValue("max_iter", o.max_iter);
  list.SetNumericValue("constr_viol_tol", o.constr_viol_tol);
  list.SetNumericValue("bound_relax_factor", o.bound_relax_factor);
  if (o.max_cpu_time > 0.0) list.SetNumericValue("max_cpu_time", o.max_cpu_time);
  list.SetStringValue("mu_strategy", o.mu_strategy);
  if (o.linear_solver == "frontal") {
    floe::ipopt_support::register_frontal_ldlt_as_ma27();
    list.SetStringValue("linear_solver", "ma27");
  } else if (o.linear_solver == "mumps") {
    list.SetStringValue("linear_solver", "mumps");
  } else {
    throw floe::core::InputError("linear_solver: expected frontal or mumps, got '" + o.linear_solver + "'");
  }
  list.SetStringValue("hessian_approximation", o.hessian == HessianMode::Exact ? "exact" : "limited-memory");
  for (const auto& [key, value] : o.ipopt)
    if (!set_any_option(app, key, value))
      throw floe::core::InputError("--ipopt " + key + "=" + value + ": expected an Ipopt option and a value of its type, got one Ipopt rejects");
}

// Debian's BLAS is OpenBLAS (pthreads): its worker threads spin in
// sched_yield after every call they help with, on the core the planner's
// second solver thread needs, for vectors of a few hundred entries where
// threads cannot pay off. One BLAS thread per caller.
void single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] {
    using SetThreads = void (*)(int);
    if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<SetThreads>(f)(1);
  });
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const SolverOptions& options, bool console) {
  single_threaded_blas();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(console);
  // Initialize from an empty stream: a stray ./ipopt.opt must not change a solve.
  std::istringstream no_options_file;
  if (app->Initialize(no_options_file) != Ipopt::Solve_Succeeded)
    throw std::runtime_error("Ipopt failed to initialise");
  apply_options(*app, options);
  return app;
}

}  // namespace

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved: return "solved";
    case SolveStatus::Acceptable: return "acceptable";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::IterationLimit: return "iteration_limit";
    case SolveStatus::TimeLimit: return "time_limit";
    case SolveStatus::Error: return "error";
  }
  return "error";
}

std::pair<std::string, std::string> parse_ipopt_option(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size())
    throw floe::core::InputError("--ipopt " + assignment + ": expected key=value, got '" + assignment + "'");
  return {assignment.substr(0, eq), assignment.substr(eq + 1)};
}

bool is_feasible(const Solution& solution, double tolerance) {
  return (solution.status == SolveStatus::Solved || solution.status == SolveStatus::Acceptable) &&
         solution.max_constraint_violation <= tolerance;
}

void starting_point(const ShootingProblem& problem, const InputMatrix& initial_inputs, InputMatrix& inputs,
                    StateMatrix& states) {
  const Constraints& c = problem.constraints;
  inputs = c.clamp_inputs(initial_inputs.leftCols(problem.steps));
  states = rollout(problem.initial_state, inputs, problem.dt);
  for (int k = 0; k < problem.steps; ++k) states.col(k) = c.clamp_state(states.col(k));
}

Solution evaluate_inputs(const ShootingProblem& problem, const InputMatrix& inputs, SolveStatus status) {
  Solution s;
  s.status = status;
  s.inputs = problem.constraints.clamp_inputs(inputs.leftCols(problem.steps));
  s.states = rollout(problem.initial_state, s.inputs, problem.dt);
  s.objective = shooting_objective(problem, s.inputs, s.states);
  s.max_constraint_violation = problem.constraints.max_violation(s.inputs, s.states);
  return s;
}

std::optional<Solution> certified_reference(const ShootingProblem& problem, double tolerance) {
  if (problem.position_cost || problem.input_reference.cols() != problem.steps) return std::nullopt;
  Solution s = evaluate_inputs(problem, problem.input_reference, SolveStatus::Solved);
  if (s.inputs != problem.input_reference || !(s.max_constraint_violation <= tolerance)) return std::nullopt;
  s.ipopt_status = "REFERENCE_CERTIFIED";
  return s;
}

bool Multipliers::fits(int steps, int ridges) const {
  const Eigen::Index n = 8 * static_cast<Eigen::Index>(steps);
  const Eigen::Index m = static_cast<Eigen::Index>(steps) * (5 + ridges);
  return z_lower.size() == n && z_upper.size() == n && lambda.size() == m;
}

Multipliers shift_multipliers(const Multipliers& duals, int shift, int steps, int ridges) {
  if (shift <= 0 || !duals.fits(steps, ridges)) return duals;
  Multipliers out = duals;
  const auto shift_blocks = [&](const Eigen::VectorXd& from, Eigen::VectorXd& to, Eigen::Index offset, int width) {
    if (width == 0) return;
    for (int k = 0; k < steps; ++k) {
      const int src = std::min(k + shift, steps - 1);
      to.segment(offset + static_cast<Eigen::Index>(k) * width, width) =
          from.segment(offset + static_cast<Eigen::Index>(src) * width, width);
    }
  };
  shift_blocks(duals.z_lower, out.z_lower, 0, 8);
  shift_blocks(duals.z_upper, out.z_upper, 0, 8);
  shift_blocks(duals.lambda, out.lambda, 0, 5);
  shift_blocks(duals.lambda, out.lambda, 5 * static_cast<Eigen::Index>(steps), ridges);
  return out;
}

struct NlpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  std::unique_ptr<floe::ipopt_support::CpuTimeLimitUser> cpu_time_limit;  // Ipopt::CpuTime on while it lives
  // The options a warm solve changes, as the cold solves have them.
  double cold_mu_init = 0.1;
  bool warm_set = false;  // the application holds the warm options now

  static constexpr const char* kPushes[] = {"warm_start_bound_push", "warm_start_bound_frac",
                                            "warm_start_slack_bound_push", "warm_start_slack_bound_frac"};
  // Switches the application between the cold options and those of a
  // primal-dual warm start (Ipopt reads its options at every OptimizeTNLP).
  void use_warm_start(bool warm, const WarmStartSettings& w) {
    Ipopt::OptionsList& list = *app->Options();
    if (warm == warm_set) return;
    if (warm) {
      list.GetNumericValue("mu_init", cold_mu_init, "");
      list.SetStringValue("warm_start_init_point", "yes");
      list.SetNumericValue("mu_init", w.mu_init);
      for (const char* key : kPushes) list.SetNumericValue(key, w.bound_push);
      list.SetNumericValue("warm_start_mult_bound_push", w.mult_bound_push);
    } else {
      list.SetStringValue("warm_start_init_point", "no");
      list.SetNumericValue("mu_init", cold_mu_init);
    }
    warm_set = warm;
  }
};

NlpSolver::NlpSolver(SolverOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->app = make_application(options_, true);
  impl_->cpu_time_limit = std::make_unique<floe::ipopt_support::CpuTimeLimitUser>(options_.max_cpu_time > 0.0);
}

NlpSolver::~NlpSolver() = default;

Solution NlpSolver::solve(const ShootingProblem& problem, const InputMatrix& initial_inputs,
                          const Multipliers* duals) {
  if (initial_inputs.cols() != problem.steps)
    throw std::invalid_argument("NlpSolver::solve: initial inputs do not span the horizon");
  const auto now = [this] { return options_.clock ? options_.clock() : 0.0; };
  const double t0 = now();
  InputMatrix inputs0;
  StateMatrix states0;
  starting_point(problem, initial_inputs, inputs0, states0);
  if (problem.constraints.bounds_empty()) {
    // Nothing satisfies the bounds (e.g. the ice margin is below z_hi): the
    // answer is "infeasible", not an error, and Ipopt is not asked.
    Solution s = evaluate_inputs(problem, inputs0, SolveStatus::Infeasible);
    s.ipopt_status = "EMPTY_BOUNDS";
    s.solve_time_s = now() - t0;
    return s;
  }

  auto* nlp = new ShootingNlp(problem, inputs0, states0);
  Ipopt::SmartPtr<Ipopt::TNLP> holder(nlp);
  nlp->set_exact_hessian(options_.hessian == HessianMode::Exact);
  const bool warm = duals != nullptr && duals->fits(problem.steps, static_cast<int>(problem.constraints.ridges.size()));
  if (warm) nlp->set_warm_start_multipliers(*duals);
  impl_->use_warm_start(warm, options_.warm);
  if (options_.max_wall_time > 0.0 && options_.clock) {
    const double deadline = t0 + options_.max_wall_time;
    nlp->set_iteration_callback([this, deadline](int) { return options_.clock() < deadline; });
  }
  Ipopt::ApplicationReturnStatus app_status = Ipopt::Internal_Error;
  try {
    app_status = impl_->app->OptimizeTNLP(holder);
  } catch (const std::exception&) {
    app_status = Ipopt::Internal_Error;
  }
  const double t1 = now();

  const bool finalized = nlp->solver_return() != Ipopt::UNASSIGNED && nlp->solution_inputs().cols() == problem.steps;
  Solution s = evaluate_inputs(problem, finalized ? nlp->solution_inputs() : inputs0,
                               finalized ? map_status(nlp->solver_return()) : SolveStatus::Error);
  s.iterations = nlp->iterations();
  s.solve_time_s = t1 - t0;
  s.warm = warm;
  if (finalized) s.duals = nlp->solution_multipliers();
  s.ipopt_status = finalized ? solver_return_name(nlp->solver_return())
                             : "APPLICATION_STATUS_" + std::to_string(static_cast<int>(app_status));
  return s;
}

Solution NlpSolver::solve(const LtpProblem& problem) {
  const ShootingProblem s = make_shooting_problem(problem, options_.gp_threads);
  return solve(s, problem.initial_inputs ? *problem.initial_inputs
                                         : default_initial_inputs(problem.constraints, problem.horizon.steps));
}

Solution NlpSolver::solve(const StpProblem& problem) {
  const ShootingProblem s = make_shooting_problem(problem);
  return solve(s, problem.initial_inputs ? *problem.initial_inputs
                                         : default_initial_inputs(problem.constraints, problem.horizon.steps));
}

std::string NlpSolver::derivative_check(const ShootingProblem& problem, const InputMatrix& initial_inputs,
                                        double perturbation, double tolerance) {
  SolverOptions o = options_;
  o.max_iter = 0;
  o.ipopt.push_back({"derivative_test", "second-order"});
  const auto text = [](double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  };
  o.ipopt.push_back({"derivative_test_perturbation", text(perturbation)});
  o.ipopt.push_back({"derivative_test_tol", text(tolerance)});
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = make_application(o, false);
  std::ostringstream report;
  Ipopt::SmartPtr<Ipopt::StreamJournal> journal = new Ipopt::StreamJournal("derivative_check", Ipopt::J_ITERSUMMARY);
  journal->SetOutputStream(&report);
  app->Jnlst()->AddJournal(Ipopt::GetRawPtr(journal));

  InputMatrix inputs0;
  StateMatrix states0;
  starting_point(problem, initial_inputs, inputs0, states0);
  auto* nlp = new ShootingNlp(problem, inputs0, states0);
  Ipopt::SmartPtr<Ipopt::TNLP> holder(nlp);
  nlp->set_exact_hessian(true);
  app->OptimizeTNLP(holder);
  return report.str();
}

}  // namespace floe::planning
