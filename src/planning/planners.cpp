#include "floe/planning/planners.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace floe::planning {

namespace {

Plan make_plan(double t0, double dt, const State& initial, const InputMatrix& inputs) {
  Plan p;
  p.t0 = t0;
  p.dt = dt;
  p.initial_state = initial;
  p.inputs = inputs;
  p.states = rollout(initial, inputs, dt);
  return p;
}

// The safe fallback from `state` at t, as a plan.
Plan fallback_plan(double t, const State& state, const Constraints& constraints, const Horizon& horizon,
                   const FallbackSettings& settings) {
  return make_plan(t, horizon.dt, state, safe_fallback_inputs(state, constraints, horizon.steps, horizon.dt, settings));
}

// The plan that stays in force at t when a call has no fresh solve: the
// previous plan shifted to t (padded at its end with the fallback), or none -
// then the caller puts the safe fallback in force. With `within_plan` the
// previous plan counts only while t is still inside it (the STP continues its
// own last solution, never its padding); without, any non-empty plan counts
// (the LTP's, whose padding is the fallback from its last state).
std::optional<Plan> previous_in_force(const std::optional<Plan>& previous, double t, bool within_plan,
                                      const Constraints& constraints, const FallbackSettings& fallback) {
  if (!previous || previous->steps() == 0) return std::nullopt;
  const int elapsed = steps_elapsed(*previous, t);
  if (within_plan && elapsed >= previous->steps()) return std::nullopt;
  return shift_plan(*previous, elapsed, constraints, fallback);
}

// The input `plan` had in force just before t (its last one once t is past
// its end); none before its first step ends or without a plan. The LTP's
// input-rate penalty starts from it.
std::optional<Input> input_before(const std::optional<Plan>& plan, double t) {
  if (!plan || plan->steps() == 0) return std::nullopt;
  const int elapsed = steps_elapsed(*plan, t);
  if (elapsed < 1) return std::nullopt;
  return Input(plan->inputs.col(std::min(elapsed, plan->steps()) - 1));
}

// `inputs` resized to n columns: cut, or padded with its last column.
InputMatrix fit_columns(const InputMatrix& inputs, int n) {
  InputMatrix out(3, n);
  for (int k = 0; k < n; ++k) out.col(k) = inputs.col(std::min<Eigen::Index>(k, inputs.cols() - 1));
  return out;
}

bool same_ridges(const std::vector<Ridge>& a, const std::vector<Ridge>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].center != b[i].center || a[i].semi_axes != b[i].semi_axes) return false;
  return true;
}

// The multipliers of a solution that needed no solve (a certified STP
// reference: every constraint inactive, the objective's gradient zero): all zero.
Multipliers zero_multipliers(int steps, int ridges) {
  Multipliers d;
  d.z_lower = Eigen::VectorXd::Zero(8 * steps);
  d.z_upper = Eigen::VectorXd::Zero(8 * steps);
  d.lambda = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(steps) * (5 + ridges));
  return d;
}

}  // namespace

const char* to_string(WarmStart mode) {
  switch (mode) {
    case WarmStart::Off: return "off";
    case WarmStart::Primal: return "primal";
    case WarmStart::PrimalDual: return "primal_dual";
  }
  return "off";
}

const char* to_string(PlanSource source) {
  switch (source) {
    case PlanSource::Solve: return "solve";
    case PlanSource::Previous: return "previous";
    case PlanSource::Fallback: return "fallback";
  }
  return "fallback";
}

int steps_elapsed(const Plan& plan, double t) {
  const double s = std::floor((t - plan.t0) / plan.dt + 1e-9 / plan.dt);
  return s > 0.0 ? static_cast<int>(s) : 0;
}

Plan shift_plan(const Plan& plan, int shift, const Constraints& constraints, const FallbackSettings& fallback) {
  const int n = plan.steps();
  if (shift <= 0 || n == 0) return plan;
  const State end = plan.states.col(n - 1);
  const InputMatrix tail = safe_fallback_inputs(end, constraints, shift, plan.dt, fallback);
  const StateMatrix tail_states = rollout(end, tail, plan.dt);
  InputMatrix inputs(3, n + shift);
  StateMatrix states(5, n + shift);
  inputs << plan.inputs, tail;
  states << plan.states, tail_states;
  Plan out;
  out.t0 = plan.t0 + shift * plan.dt;
  out.dt = plan.dt;
  out.initial_state = states.col(shift - 1);
  out.inputs = inputs.middleCols(shift, n);
  out.states = states.middleCols(shift, n);
  return out;
}

// ---- LTP --------------------------------------------------------------------

LtpPlanner::LtpPlanner(SolverOptions options, LtpPlannerSettings settings) : settings_(settings) {
  for (int i = 0; i < std::max(1, settings_.threads); ++i) solvers_.push_back(std::make_unique<NlpSolver>(options));
  if (settings_.background_alternatives) background_solver_ = std::make_unique<NlpSolver>(options);
}

LtpPlanResult LtpPlanner::plan(const LtpProblem& problem, double t, const std::optional<Plan>& previous) {
  ShootingProblem sp = make_shooting_problem(problem);
  if (!sp.previous_input) sp.previous_input = input_before(previous, t);
  const int n = problem.horizon.steps;
  std::vector<InitialGuess> guesses;
  const std::optional<Plan> shifted = previous_in_force(previous, t, false, problem.constraints, settings_.fallback);
  const bool warm = settings_.warm_start != WarmStart::Off && shifted;
  const std::size_t per_call = static_cast<std::size_t>(std::max(0, settings_.alternatives_per_call));
  const bool spread = warm && per_call > 0;
  // The previous call's background alternatives: waited for (they are done
  // unless this call came early), and each feasible one, shifted to t, is a
  // start beside the warm start.
  std::vector<InitialGuess> carried;
  int background_iterations = 0;
  if (background_) {
    const std::vector<Solution> done = background_->solutions.get();
    for (std::size_t j = 0; j < done.size(); ++j) {
      background_iterations += done[j].iterations;
      if (!spread || !is_feasible(done[j], settings_.feasibility_tol)) continue;
      const Plan solved = make_plan(background_->t0, background_->dt, background_->state, done[j].inputs);
      if (const auto moved = previous_in_force(solved, t, false, problem.constraints, settings_.fallback))
        carried.emplace_back(background_->guesses[j].name + "+bg", fit_columns(moved->inputs, n));
    }
    background_.reset();
  }
  if (warm) {
    InitialGuess start("warm", fit_columns(shifted->inputs, n));
    // The duals belong to the plan in force only when this planner's last
    // call solved it (and the constraint rows are the same ones).
    if (settings_.warm_start == WarmStart::PrimalDual && duals_ && previous->t0 == duals_->t0 &&
        previous->steps() == n && same_ridges(duals_->ridges, problem.constraints.ridges))
      start.duals = shift_multipliers(duals_->multipliers, steps_elapsed(*previous, t), n,
                                      static_cast<int>(problem.constraints.ridges.size()));
    guesses.push_back(std::move(start));
  }
  for (auto& c : carried) guesses.push_back(std::move(c));
  // Rounds are counted over warm calls only: the first warm call has one.
  const bool alternatives_now =
      !warm || warm_calls_++ % static_cast<std::size_t>(std::max(1, settings_.alternatives_every)) == 0;
  // The alternatives: the ranked guesses when all are solved at once (no
  // warm start, or alternatives_per_call 0); when they are spread round-robin
  // over calls, the fixed list, whose order does not change from call to
  // call, so the rotation visits every direction in turn. (Measured on the
  // 1200 s mission: round-robin over re-ranked lists gave mean Chla 1.05
  // mg/m^3 against 1.13 over the fixed list.)
  const InputMatrix* first = problem.initial_inputs ? &*problem.initial_inputs : nullptr;
  std::vector<InitialGuess> alternatives;
  if (!spread)
    alternatives = ranked_guesses(sp, settings_.guesses, first);
  else if (alternatives_now)
    alternatives = initial_guesses(problem.state, problem.constraints, problem.horizon, settings_.guesses, first);
  const bool background = spread && background_solver_ != nullptr;
  std::vector<InitialGuess> later;  // this call's alternatives, solved after it (background)
  if (spread && !alternatives_now) {
    // the warm start alone this call
  } else if (spread && per_call < alternatives.size()) {
    for (std::size_t j = 0; j < per_call; ++j)
      (background ? later : guesses).push_back(std::move(alternatives[(rotation_ + j) % alternatives.size()]));
    rotation_ = (rotation_ + per_call) % alternatives.size();
  } else if (background) {
    for (auto& g : alternatives) later.push_back(std::move(g));
  } else {
    for (auto& g : alternatives) guesses.push_back(std::move(g));
  }

  std::vector<NlpSolver*> solvers;
  for (auto& s : solvers_) solvers.push_back(s.get());
  // Threads no start needs this call (the warm start alone) share the GP
  // evaluations instead; the answers are the same bits either way.
  const std::size_t spare = guesses.empty() ? 1 : solvers.size() / guesses.size();
  ShootingProblem split_gp;
  if (spare > 1) {
    split_gp = make_shooting_problem(problem, static_cast<int>(spare));
    split_gp.previous_input = sp.previous_input;
  }
  const MultistartResult ms = solve_multistart(solvers, spare > 1 ? split_gp : sp, guesses, settings_.feasibility_tol);
  if (!later.empty()) {
    // On its own solver and thread, from this call's problem (sp owns its GP copy).
    background_.emplace();
    background_->t0 = t;
    background_->state = problem.state;
    background_->dt = problem.horizon.dt;
    background_->guesses = std::move(later);
    NlpSolver* solver = background_solver_.get();
    const std::vector<InitialGuess>* pending = &background_->guesses;
    background_->solutions = std::async(std::launch::async, [solver, sp, pending] {
      std::vector<Solution> out;
      for (const InitialGuess& g : *pending) out.push_back(solver->solve(sp, g.inputs));
      return out;
    });
  }
  LtpPlanResult result;
  result.status = ms.best.status;
  result.winner = ms.winner;
  result.starts = ms.starts;
  result.total_iterations = ms.total_iterations + background_iterations;
  result.total_time_s = ms.total_time_s;
  duals_.reset();
  if (ms.winner >= 0) {
    result.winner_name = ms.starts[static_cast<std::size_t>(ms.winner)].name;
    result.source = PlanSource::Solve;
    result.plan = make_plan(t, problem.horizon.dt, problem.state, ms.best.inputs);
    if (settings_.warm_start == WarmStart::PrimalDual) duals_ = Duals{t, problem.constraints.ridges, ms.best.duals};
    return result;
  }
  result.message = std::string("no feasible start (best status ") + to_string(ms.best.status) +
                   ", worst constraint: " + problem.constraints.worst_violation(ms.best.inputs, ms.best.states).describe() +
                   ")";
  if (shifted) {
    result.source = PlanSource::Previous;
    result.plan = *shifted;
    result.message += ": the previous plan stays in force";
  } else {
    result.source = PlanSource::Fallback;
    result.plan = fallback_plan(t, problem.state, problem.constraints, problem.horizon, settings_.fallback);
    result.message += ": no previous plan, the safe fallback is in force";
  }
  return result;
}

LtpPlanResult LtpPlanner::reject_late(const LtpPlanResult& late, double t, const std::optional<Plan>& previous,
                                      const Constraints& constraints, const LtpPlannerSettings& settings) {
  LtpPlanResult result = late;
  result.winner = -1;
  result.winner_name.clear();
  result.message = "the solve was late";
  if (auto kept = previous_in_force(previous, t, false, constraints, settings.fallback)) {
    result.source = PlanSource::Previous;
    result.plan = std::move(*kept);
    result.message += ": the previous plan stays in force";
  } else {
    // The late plan's own start state is the best knowledge of where the vehicle was.
    const Plan& p = late.plan;
    result.source = PlanSource::Fallback;
    result.plan = fallback_plan(p.t0, p.initial_state, constraints, Horizon{std::max(1, p.steps()), p.dt},
                                settings.fallback);
    result.plan = shift_plan(result.plan, steps_elapsed(result.plan, t), constraints, settings.fallback);
    result.message += ": no previous plan, the safe fallback is in force";
  }
  return result;
}

// ---- STP --------------------------------------------------------------------

StpPlanner::StpPlanner(SolverOptions options, StpPlannerSettings settings)
    : solver_(std::move(options)), settings_(settings) {}

StpStepResult StpPlanner::step(const StpProblem& problem, double t) {
  ShootingProblem sp = make_shooting_problem(problem);
  if (settings_.ice_recovery)
    sp.constraints.recovery_z_min = ice_recovery_bounds(problem.state, problem.constraints, problem.horizon);
  // Tracking: the reference itself is the natural first guess; in the loop
  // (warm_start) the previous call's solution shifted to t.
  InputMatrix guess = problem.initial_inputs ? *problem.initial_inputs : sp.input_reference;
  Multipliers duals;
  const int ridges = static_cast<int>(problem.constraints.ridges.size());
  if (settings_.warm_start != WarmStart::Off && !problem.initial_inputs && warm_ &&
      warm_->plan.steps() == problem.horizon.steps && same_ridges(warm_->ridges, problem.constraints.ridges)) {
    const int shift = steps_elapsed(warm_->plan, t);
    if (shift < problem.horizon.steps) {
      guess = shift_plan(warm_->plan, shift, problem.constraints, settings_.fallback).inputs;
      if (settings_.warm_start == WarmStart::PrimalDual)
        duals = shift_multipliers(warm_->multipliers, shift, problem.horizon.steps, ridges);
    }
  }
  warm_.reset();
  StpStepResult result;
  for (double z : sp.constraints.recovery_z_min)
    result.ice_recovery_m = std::max(result.ice_recovery_m, sp.constraints.z_min() - z);
  std::optional<Solution> certified;
  // A feasible reference is the optimum only when it costs no input rate too.
  if (settings_.certify_reference && input_rate_objective(sp, sp.input_reference) == 0.0)
    certified = certified_reference(sp, settings_.feasibility_tol);
  result.solution = certified ? std::move(*certified) : solver_.solve(sp, guess, duals.empty() ? nullptr : &duals);
  if (is_feasible(result.solution, settings_.feasibility_tol)) {
    result.source = PlanSource::Solve;
    result.plan = make_plan(t, problem.horizon.dt, problem.state, result.solution.inputs);
    last_ = result.plan;
    if (settings_.warm_start != WarmStart::Off)
      warm_ = WarmPoint{result.plan, problem.constraints.ridges,
                        certified ? zero_multipliers(problem.horizon.steps, ridges) : result.solution.duals};
    if (result.ice_recovery_m > 0.0) {
      std::ostringstream m;
      m << "ice recovery: the state starts above the ice margin; the plan dives to it (bound relaxed by up to "
        << std::setprecision(3) << result.ice_recovery_m << " m)";
      result.message = m.str();
    }
    return result;
  }
  result.message = std::string("STP solve ") + to_string(result.solution.status) + " (worst constraint: " +
                   sp.constraints.worst_violation(result.solution.inputs, result.solution.states).describe() + ")";
  if (auto kept = previous_in_force(last_, t, true, problem.constraints, settings_.fallback)) {
    result.source = PlanSource::Previous;
    result.plan = std::move(*kept);
    result.message += ": the rest of the last feasible solution is in force";
  } else {
    result.source = PlanSource::Fallback;
    result.plan = fallback_plan(t, problem.state, problem.constraints, problem.horizon, settings_.fallback);
    result.message += ": the safe fallback is in force";
  }
  return result;
}

// ---- Lead rule --------------------------------------------------------------

LeadRuleResult apply_lead_rule(const State& planner_state, const Eigen::Vector3d& p_vehicle, double max_lead,
                               const Constraints& constraints, const InputMatrix& continuation, double dt,
                               double tolerance) {
  LeadRuleResult out;
  out.state = planner_state;
  const Eigen::Vector3d lead_vector = planner_state.head<3>() - p_vehicle;
  out.lead = lead_vector.norm();
  if (!(out.lead > max_lead)) return out;
  // The point on the sphere, kept inside the position bounds: a vehicle that
  // ran wide past a bound never drags the planner state out of it.
  Eigen::Vector3d on_sphere = p_vehicle + lead_vector * (max_lead / out.lead);
  const Eigen::Vector3d unclamped = on_sphere;
  on_sphere.x() = constraints.bounds.x.clamp(on_sphere.x());
  on_sphere.y() = constraints.bounds.y.clamp(on_sphere.y());
  on_sphere.z() = constraints.bounds.z.clamp(on_sphere.z());
  const double sphere_lead = on_sphere == unclamped ? max_lead : (on_sphere - p_vehicle).norm();
  // s = 0: the sphere point; s = 1: eta_check.
  const auto at = [&](double s) {
    State st = planner_state;
    st.head<3>() = on_sphere + s * (planner_state.head<3>() - on_sphere);
    return st;
  };
  const auto admissible = [&](const State& st) {
    if (continuation.cols() == 0) return constraints.max_state_violation(st) <= tolerance;
    return constraints.max_violation(continuation, rollout(st, continuation, dt)) <= tolerance;
  };
  out.pulled = true;
  out.state = at(0.0);
  out.lead = sphere_lead;
  if (admissible(out.state) || !admissible(planner_state)) return out;
  const double segment = (planner_state.head<3>() - on_sphere).norm();  // m
  double infeasible = 0.0, feasible = 1.0;  // invariant: at(feasible) is admissible
  while ((feasible - infeasible) * segment > 1e-3) {  // to 1 mm
    const double mid = 0.5 * (infeasible + feasible);
    (admissible(at(mid)) ? feasible : infeasible) = mid;
  }
  out.state = at(feasible);
  out.lead = (out.state.head<3>() - p_vehicle).norm();
  out.held_off = true;
  return out;
}

}  // namespace floe::planning
