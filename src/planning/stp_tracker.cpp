#include "floe/planning/stp_tracker.hpp"

#include "floe/planning/fallback.hpp"

#include <algorithm>
#include <utility>

namespace floe::planning {

StpTracker::StpTracker(SolverOptions options, StpTrackerSettings settings, StpPlannerSettings planner)
    : settings_(settings), planner_(std::move(options), planner) {}

void StpTracker::add_ltp_plan(Plan plan, double valid_from) { pending_.emplace_back(valid_from, std::move(plan)); }

StpReference stp_reference(double t, const std::optional<Plan>& ltp_plan, bool stale, const State& state,
                           const Constraints& constraints, const StpTrackerSettings& settings) {
  StpReference ref;
  if (ltp_plan && stale) {
    ref.inputs = safe_fallback_inputs(state, constraints, settings.steps, settings.dt);
    ref.dt = settings.dt;
    ref.offset = 0.0;
  } else if (ltp_plan) {
    ref.inputs = ltp_plan->inputs;
    ref.dt = ltp_plan->dt;
    ref.offset = std::max(0.0, t - ltp_plan->t0);
  } else {
    Constraints bounds_only;
    bounds_only.bounds = constraints.bounds;
    ref.inputs = default_initial_inputs(bounds_only, 1);
    ref.dt = settings.dt;
    ref.offset = 0.0;
  }
  return ref;
}

StpCycle StpTracker::step(double t, const State& vehicle, const Constraints& constraints) {
  while (!pending_.empty() && pending_.front().first <= t) {
    ltp_ = std::move(pending_.front().second);
    pending_.pop_front();
  }
  if (!state_)
    state_ = vehicle;
  else if (t > t_prev_)
    *state_ = rk4_step(*state_, input_, t - t_prev_);

  ltp_stale_ = ltp_ && t - ltp_->t0 > settings_.ltp_max_age;
  StpCycle cycle;
  StpProblem problem;
  problem.constraints = constraints;
  cycle.lead = apply_lead_rule(*state_, vehicle.head<3>(), settings_.max_lead, problem.constraints, continuation_,
                               settings_.dt);
  *state_ = cycle.lead.state;
  if (cycle.lead.pulled) {
    ++lead_pulls_;
    if (cycle.lead.held_off) ++lead_held_off_;
  }
  problem.state = *state_;
  problem.horizon = Horizon{settings_.steps, settings_.dt};
  problem.reference = stp_reference(t, ltp_, ltp_stale_, *state_, constraints, settings_);
  problem.tracking = settings_.tracking;
  problem.input_rate = settings_.input_rate;
  problem.previous_input = input_;
  cycle.result = planner_.step(problem, t);
  if (cycle.result.ice_recovery_m > 0.0 && cycle.result.source == PlanSource::Solve) ++ice_recoveries_;
  input_ = cycle.result.plan.inputs.col(0);
  continuation_ = cycle.result.plan.inputs.rightCols(cycle.result.plan.inputs.cols() - 1);
  t_prev_ = t;
  cycle.state = *state_;
  cycle.input = input_;
  return cycle;
}

}  // namespace floe::planning
