// floe-stp: the short-term planner (paper Section 3.3) and the planner state.
//
//   stp:
//     rate: 5                   # Hz = 1 / T_stp
//     steps: 10                 # N_stp (the step length is 1 / rate)
//     tracking: [1, 1, 1]       # diag Gamma
//     max_lead: 4               # m, see "lead rule" below (keep it below the planner's ridge distance)
//     solver: {...}             # runtime::load_solver_options
//   planner: {...}              # bounds, clearance (shared with floe-ltp)
//
// Every T_stp it
//  1. advances the continuous planner state eta_check(t) with the STP input
//     that was in force since the last step (Remark 1: eta_check' = f_c(eta_check, nu_stp));
//  2. applies the lead rule (planning::apply_lead_rule): when the vehicle
//     cannot keep up and |p_check - p_vehicle| exceeds max_lead, p_check is
//     pulled back onto the sphere of radius max_lead around the vehicle (pitch
//     and heading kept), so the reference never runs away - but no farther
//     than keeps the rest of the plan in force within the constraints;
//  3. solves the STP (eq. 6) from eta_check(t) tracking the LTP plan in force
//     (the latest LTP_PLAN with valid_from <= t), under the same safety
//     constraints - under ice recovery (stp.ice_recovery, problem.hpp) when
//     the state starts above the ice margin because a DVL reading raised it;
//     on failure the rest of its last feasible solution, when that
//     runs out the safe fallback (level off, descend away from the ice, keep
//     clear of ridges) - never an unconstrained reference;
//  4. publishes PLANNER_REFERENCE (p_check, v_check, the input in force) for
//     floe-control, and STP_PLAN.
// Before the first LTP plan it tracks straight ahead at the lowest speed.
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <cmath>
#include <deque>
#include <memory>
#include <optional>

#include "floe/planning/config.hpp"
#include "floe/planning/model.hpp"
#include "floe/planning/planners.hpp"
#include "floe/runtime/planner_link.hpp"
#include "floe/runtime/process.hpp"

namespace {

using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::seconds_to_utime;
using floe::runtime::utime_to_seconds;

class StpProcess : public Process {
 public:
  explicit StpProcess(const ProcessContext& ctx) : Process(ctx) {
    floe::runtime::load_planner_settings(document().optional_section("planner"), settings_);
    auto r = section();
    double rate = 5.0;
    const std::int64_t period = floe::runtime::read_rate(r, "rate", rate, run_config().clock);
    r.optional("steps", steps_, floe::core::int_in_range(1, 1000));
    r.optional("tracking", tracking_);
    r.optional("max_lead", max_lead_, floe::core::in_range(0.5, 1000.0));
    floe::planning::SolverOptions options;
    floe::runtime::load_process_solver_options(r.optional_section("solver"), lockstep(), options);
    options.clock = floe::runtime::wall_clock_seconds;
    floe::planning::StpPlannerSettings stp_settings;
    stp_settings.ice_recovery = true;  // the process default; stp.ice_recovery: false turns it off
    floe::planning::load_stp_planner_settings(r, stp_settings);  // certify_reference, ...; finishes the block
    dt_ = 1.0 / rate;
    planner_ = std::make_unique<floe::planning::StpPlanner>(options, stp_settings);

    subscribe<floe_msgs::vehicle_state_t>("VEHICLE_STATE", [this](const floe_msgs::vehicle_state_t& m) { vehicle_ = m; });
    subscribe<floe_msgs::ice_altitude_t>("ICE_ALTITUDE", [this](const floe_msgs::ice_altitude_t& m) { ice_ = m; });
    subscribe<floe_msgs::ridge_detections_t>("RIDGE_DETECTIONS",
                                             [this](const floe_msgs::ridge_detections_t& m) { ridges_ = m; });
    subscribe<floe_msgs::plan_t>("LTP_PLAN", [this](const floe_msgs::plan_t& m) { pending_ltp_.push_back(m); });
    publishes<floe_msgs::planner_reference_t>("PLANNER_REFERENCE");
    publishes<floe_msgs::plan_t>("STP_PLAN");
    add_task("stp", rate, period, [this](std::int64_t t) { step(t); });
  }

 private:
  void take_ltp_plans(std::int64_t t) {
    while (!pending_ltp_.empty() && pending_ltp_.front().valid_from_utime <= t) {
      ltp_ = pending_ltp_.front();
      pending_ltp_.pop_front();
    }
  }

  floe::planning::StpReference reference(double t_s) const {
    floe::planning::StpReference ref;
    if (ltp_) {
      const auto plan = floe::runtime::from_message(*ltp_);
      ref.inputs = plan.inputs;
      ref.dt = plan.dt;
      ref.offset = std::max(0.0, t_s - plan.t0);
    } else {
      floe::planning::Constraints bounds_only;
      bounds_only.bounds = settings_.bounds;
      ref.inputs = floe::planning::default_initial_inputs(bounds_only, 1);
      ref.dt = dt_;
      ref.offset = 0.0;
    }
    return ref;
  }

  void step(std::int64_t t) {
    take_ltp_plans(t);
    if (!vehicle_) return;  // nothing to plan from yet
    const double ts = utime_to_seconds(t);
    const Eigen::Vector3d p_vehicle(vehicle_->eta[0], vehicle_->eta[1], vehicle_->eta[2]);
    if (!state_) {
      state_ = floe::planning::State(vehicle_->eta[0], vehicle_->eta[1], vehicle_->eta[2], vehicle_->eta[4],
                                     vehicle_->eta[5]);
    } else if (ts > t_prev_) {
      *state_ = floe::planning::rk4_step(*state_, input_, ts - t_prev_);
    }
    floe::planning::StpProblem problem;
    problem.constraints = floe::runtime::make_constraints(settings_, ice_, ridges_);
    // Lead rule (planners.hpp), keeping the rest of the plan in force feasible.
    const floe::planning::LeadRuleResult lead =
        floe::planning::apply_lead_rule(*state_, p_vehicle, max_lead_, problem.constraints, continuation_, dt_);
    *state_ = lead.state;
    if (lead.pulled) {
      ++lead_limited_;
      if (lead.held_off) ++lead_held_off_;
      if (lead_limited_ == 1 || lead_limited_ % 100 == 0)
        warn("planner state pulled back toward the vehicle " + std::to_string(lead_limited_) + " times so far (" +
             std::to_string(lead_held_off_) + " of them held farther than max_lead " + std::to_string(max_lead_) +
             " m to keep the plan in force feasible)");
    }
    problem.state = *state_;
    problem.horizon = floe::planning::Horizon{steps_, dt_};
    problem.reference = reference(ts);
    problem.tracking = Eigen::Vector3d(tracking_[0], tracking_[1], tracking_[2]);
    const floe::planning::StpStepResult result = planner_->step(problem, ts);
    if (result.ice_recovery_m > 0.0 && result.source == floe::planning::PlanSource::Solve &&
        (++ice_recoveries_ == 1 || ice_recoveries_ % 50 == 0))
      warn(result.message + " (" + std::to_string(ice_recoveries_) + " recovery solves so far)");
    input_ = result.plan.inputs.col(0);
    continuation_ = result.plan.inputs.rightCols(result.plan.inputs.cols() - 1);
    t_prev_ = ts;

    floe_msgs::planner_reference_t ref{};
    ref.utime = t;
    const double u = input_[0], theta = (*state_)[3], psi = (*state_)[4];
    const double v[3] = {u * std::cos(psi) * std::cos(theta), u * std::sin(psi) * std::cos(theta), -u * std::sin(theta)};
    for (int i = 0; i < 3; ++i) {
      ref.position[i] = (*state_)[i];
      ref.velocity[i] = v[i];
      ref.input[i] = input_[i];
    }
    for (int i = 0; i < 5; ++i) ref.state[i] = (*state_)[i];
    using R = floe_msgs::planner_reference_t;
    ref.source = result.source == floe::planning::PlanSource::Solve      ? R::STP_SOLUTION
                 : result.source == floe::planning::PlanSource::Previous ? R::STP_PREVIOUS
                                                                         : R::SAFE_FALLBACK;
    ref.lead_distance = lead.lead;
    publish("PLANNER_REFERENCE", ref);

    floe_msgs::plan_t plan = floe::runtime::to_message(result.plan, "stp");
    plan.utime = t;
    plan.valid_from_utime = t;
    plan.seq = seq_++;
    plan.status = result.source == floe::planning::PlanSource::Fallback
                      ? static_cast<std::int8_t>(floe_msgs::plan_t::FALLBACK)
                      : floe::runtime::status_code(result.solution.status);
    plan.in_force_is_new = result.source == floe::planning::PlanSource::Solve;
    plan.iterations = result.solution.iterations;
    plan.solve_time_s = result.solution.solve_time_s;
    plan.objective = result.solution.objective;
    plan.max_constraint_violation = result.solution.max_constraint_violation;
    plan.num_starts = 1;
    plan.message = result.message;
    publish("STP_PLAN", plan);
    if (result.source != floe::planning::PlanSource::Solve) {
      const double pos[3] = {(*state_)[0], (*state_)[1], (*state_)[2]};
      publish_event(floe_msgs::mission_event_t::PLANNER_FAILURE, floe_msgs::mission_event_t::SEV_WARNING,
                    "stp: " + std::string(floe::planning::to_string(result.source)) + " in force: " + result.message, 0.0,
                    pos);
    }
  }

  floe::runtime::PlannerSettings settings_;
  int steps_ = 10;
  std::array<double, 3> tracking_{1.0, 1.0, 1.0};
  double max_lead_ = 4.0;
  double dt_ = 0.2;
  std::unique_ptr<floe::planning::StpPlanner> planner_;
  std::optional<floe_msgs::vehicle_state_t> vehicle_;
  std::optional<floe_msgs::ice_altitude_t> ice_;
  std::optional<floe_msgs::ridge_detections_t> ridges_;
  std::deque<floe_msgs::plan_t> pending_ltp_;
  std::optional<floe_msgs::plan_t> ltp_;
  std::optional<floe::planning::State> state_;
  floe::planning::Input input_ = floe::planning::Input(2.0, 0.0, 0.0);
  double t_prev_ = 0.0;
  floe::planning::InputMatrix continuation_;  // the plan in force after its first input (3 x N-1)
  std::int64_t lead_limited_ = 0;
  std::int64_t lead_held_off_ = 0;
  std::int64_t ice_recoveries_ = 0;
  std::int64_t seq_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<StpProcess>(
      argc, argv, "floe-stp", "Short-term planner (Ipopt, 5 Hz): the safe planner reference that floe-control tracks.");
}
