#include "floe/planning/ltp_session.hpp"

#include <cmath>
#include <utility>

namespace floe::planning {

double exploitation_weight(double gain, double exponent, std::size_t samples) {
  return gain * std::pow(static_cast<double>(samples), exponent);
}

LtpWeights LtpWeightSchedule::at(std::size_t samples) const {
  LtpWeights w;
  w.objective = objective;
  w.level_set = level_set;
  w.level = level;
  w.variance = variance;
  w.mean = exploitation_weight(mean_gain, mean_exponent, samples);
  w.input = input;
  w.input_rate = input_rate;
  return w;
}

std::optional<State> ltp_start_state(double t, const std::optional<PlannerStateSample>& planner_state,
                                     const std::optional<State>& vehicle) {
  if (planner_state) {
    const double age = t - planner_state->t;
    return age > 0 ? rk4_step(planner_state->state, planner_state->input, age) : planner_state->state;
  }
  return vehicle;
}

LtpSession::LtpSession(SolverOptions options, LtpPlannerSettings settings, Horizon horizon, LtpWeightSchedule weights,
                       std::optional<LawnmowerSpec> lawnmower)
    : planner_(std::move(options), settings), horizon_(horizon), weights_(weights) {
  if (lawnmower) lawnmower_ = std::make_unique<LawnmowerPlanner>(*lawnmower);
}

LtpCycleResult LtpSession::plan(double t, const State& eta, const floe::gp::GaussianProcess& gp,
                                const Constraints& constraints) {
  LtpCycleResult out;
  if (lawnmower_) {
    out.plan = lawnmower_->plan(eta, t, constraints, horizon_);
    out.source = PlanSource::Solve;
    out.status = SolveStatus::Solved;
    out.winner = 0;
    out.max_violation = constraints.max_violation(out.plan.inputs, out.plan.states);
    out.message = "lawnmower waypoint " + std::to_string(lawnmower_->current_waypoint());
    previous_ = out.plan;
    return out;
  }
  LtpProblem problem;
  problem.gp = gp;
  problem.state = eta;
  problem.constraints = constraints;
  problem.horizon = horizon_;
  problem.weights = weights_.at(gp.size());
  const LtpPlanResult result = planner_.plan(problem, t, previous_);
  const bool fresh = result.source == PlanSource::Solve;
  out.plan = result.plan;
  out.source = result.source;
  out.status = result.status;
  out.iterations = result.total_iterations;
  out.solve_time_s = result.total_time_s;
  out.winner = result.winner;
  out.num_starts = static_cast<int>(result.starts.size());
  // A fresh plan is the winner's solution (the same inputs, rolled out from
  // the same state), so its objective is the solve's; a kept plan was not
  // solved for this problem and is evaluated on it.
  out.objective = fresh ? result.starts[static_cast<std::size_t>(result.winner)].solution.objective
                        : ltp_objective(problem, result.plan.inputs, result.plan.states);
  out.max_violation = constraints.max_violation(result.plan.inputs, result.plan.states);
  out.message = fresh ? result.winner_name : result.message;
  previous_ = result.plan;
  return out;
}

}  // namespace floe::planning
