// floe-stp: the short-term planner (paper Section 3.3) and the planner state.
//
//   stp:
//     rate: 5                   # Hz = 1 / T_stp
//     steps: 10                 # N_stp (the step length is 1 / rate)
//     tracking: [1, 1, 1]       # diag Gamma
//     max_lead: 4               # m, see "lead rule" below (keep it below the planner's ridge distance)
//     warm_start: off           # off | primal | primal_dual: how a solve after a successful one starts (planners.hpp)
//     solver: {...}             # runtime::load_solver_options
//   planner: {...}              # bounds, clearance (shared with floe-ltp)
//
// Every T_stp it runs one cycle of planning::StpTracker (stp_tracker.hpp: the
// planner state eta_check(t), the lead rule, the STP solve, the rest of the
// last solution or the safe fallback on failure) on the latest vehicle state,
// DVL reading and ridge detections, with the LTP plans as they come into
// force (valid_from), and publishes PLANNER_REFERENCE (p_check, v_check, the
// input in force and the inputs of the whole plan in force, its horizon) for
// floe-control, and STP_PLAN.
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "floe/core/input_age.hpp"
#include "floe/planning/config.hpp"
#include "floe/planning/model.hpp"
#include "floe/planning/planners.hpp"
#include "floe/planning/stp_tracker.hpp"
#include "floe/runtime/planner_link.hpp"
#include "floe/runtime/process.hpp"

namespace {

namespace channels = floe::runtime::channels;
using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::seconds_to_utime;
using floe::runtime::utime_to_seconds;

class StpProcess : public Process {
 public:
  explicit StpProcess(const ProcessContext& ctx) : Process(ctx) {
    floe::runtime::load_planner_settings(document().optional_section("planner"), settings_);
    floe::runtime::apply_box_margin(document(), settings_);  // position bounds inside world.box
    auto r = section();
    floe::planning::StpConfig config;
    floe::planning::load_stp_config(r, config);  // every key of the block
    const std::int64_t period = floe::runtime::period_for_rate(r, "rate", config.rate, run_config().clock);
    const floe::planning::SolverOptions options = floe::runtime::process_solver_options(config.solver, lockstep());
    floe::planning::LtpConfig ltp;  // its rate and steps give how old its plan may get (StpConfig::tracker)
    floe::planning::load_ltp_config(document().optional_section("ltp"), ltp);
    const floe::planning::StpTrackerSettings tracker = config.tracker(ltp);
    tracker_ = std::make_unique<floe::planning::StpTracker>(options, tracker, config.planner);

    subscribe(channels::kVehicleState, [this](const floe_msgs::vehicle_state_t& m) { vehicle_ = m; });
    subscribe(channels::kIceAltitude, [this](const floe_msgs::ice_altitude_t& m) {
      if (floe::runtime::usable_ice_reading(m)) ice_ = m;  // a non-finite reading keeps the last good one
    });
    subscribe(channels::kRidgeDetections, [this](const floe_msgs::ridge_detections_t& m) { ridges_ = m; });
    subscribe(channels::kLtpPlan, [this](const floe_msgs::plan_t& m) {
      tracker_->add_ltp_plan(floe::runtime::from_message(m), utime_to_seconds(m.valid_from_utime));
    });
    planner_reference_out_ = publishes(channels::kPlannerReference);
    stp_plan_out_ = publishes(channels::kStpPlan);
    add_task("stp", config.rate, period, [this](std::int64_t t) { step(t); });
  }

 private:
  void step(std::int64_t t) {
    if (!vehicle_) return;  // nothing to plan from yet
    const double ts = utime_to_seconds(t);
    const floe::planning::State vehicle(vehicle_->eta[0], vehicle_->eta[1], vehicle_->eta[2], vehicle_->eta[4],
                                        vehicle_->eta[5]);
    const floe::planning::StpCycle cycle =
        tracker_->step(ts, vehicle, floe::runtime::make_constraints(settings_, ice_, ridges_));
    const floe::planning::StpStepResult& result = cycle.result;
    if (tracker_->ltp_stale() != ltp_stale_) {
      ltp_stale_ = tracker_->ltp_stale();
      publish_event(ltp_stale_ ? floe_msgs::mission_event_t::FAULT : floe_msgs::mission_event_t::INFO,
                    ltp_stale_ ? floe_msgs::mission_event_t::SEV_WARNING : floe_msgs::mission_event_t::SEV_INFO,
                    ltp_stale_ ? "stp: the LTP plan in force is older than " +
                                     std::to_string(tracker_->settings().ltp_max_age) +
                                     " s: tracking the safe fallback"
                               : "stp: a fresh LTP plan is in force again");
    }
    // The lead rule says when it engages and when it releases (its counts are
    // in the summary's lead_rule block), on the process log, not as a warning.
    if (cycle.lead.pulled != lead_engaged_) {
      lead_engaged_ = cycle.lead.pulled;
      if (lead_engaged_) lead_engaged_at_ = ts;
      std::cout << name() << ": t=" << ts << " s: lead rule "
                << (lead_engaged_ ? "engaged (the vehicle lags the planner state by more than max_lead)"
                                  : "released after " + std::to_string(ts - lead_engaged_at_) + " s")
                << "; " << tracker_->lead_pulls() << " cycles pulled back so far\n";
    }
    if (result.ice_recovery_m > 0.0 && result.source == floe::planning::PlanSource::Solve &&
        (tracker_->ice_recoveries() == 1 || tracker_->ice_recoveries() % 50 == 0))
      warn(result.message + " (" + std::to_string(tracker_->ice_recoveries()) + " recovery solves so far)");

    floe_msgs::planner_reference_t ref{};
    ref.utime = t;
    const double u = cycle.input[0], theta = cycle.state[3], psi = cycle.state[4];
    const double v[3] = {u * std::cos(psi) * std::cos(theta), u * std::sin(psi) * std::cos(theta), -u * std::sin(theta)};
    for (int i = 0; i < 3; ++i) {
      ref.position[i] = cycle.state[i];
      ref.velocity[i] = v[i];
      ref.input[i] = cycle.input[i];
    }
    for (int i = 0; i < 5; ++i) ref.state[i] = cycle.state[i];
    using R = floe_msgs::planner_reference_t;
    ref.source = result.source == floe::planning::PlanSource::Solve      ? R::STP_SOLUTION
                 : result.source == floe::planning::PlanSource::Previous ? R::STP_PREVIOUS
                                                                         : R::SAFE_FALLBACK;
    ref.lead_distance = cycle.lead.lead;
    // The plan in force from t, so that floe-control follows it through lost
    // or late references (its inputs start with cycle.input).
    const floe::planning::Plan& in_force = result.plan;
    ref.horizon_dt = in_force.dt;
    ref.horizon_steps = static_cast<std::int16_t>(in_force.steps());
    ref.horizon_input.assign(in_force.steps(), std::vector<double>(3));
    for (int k = 0; k < in_force.steps(); ++k)
      for (int i = 0; i < 3; ++i) ref.horizon_input[k][i] = in_force.inputs(i, k);
    planner_reference_out_.publish(ref);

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
    stp_plan_out_.publish(plan);
    if (result.source != floe::planning::PlanSource::Solve) {
      const double pos[3] = {cycle.state[0], cycle.state[1], cycle.state[2]};
      publish_event(floe_msgs::mission_event_t::PLANNER_FAILURE, floe_msgs::mission_event_t::SEV_WARNING,
                    "stp: " + std::string(floe::planning::to_string(result.source)) + " in force: " + result.message, 0.0,
                    pos);
    }
  }

  floe::runtime::PlannerSettings settings_;
  std::unique_ptr<floe::planning::StpTracker> tracker_;
  std::optional<floe_msgs::vehicle_state_t> vehicle_;
  std::optional<floe_msgs::ice_altitude_t> ice_;
  std::optional<floe_msgs::ridge_detections_t> ridges_;
  std::int64_t seq_ = 0;
  bool ltp_stale_ = false;  // the LTP plan in force is past stp.ltp_max_age
  bool lead_engaged_ = false;
  double lead_engaged_at_ = 0.0;
  floe::runtime::Publisher<floe_msgs::planner_reference_t> planner_reference_out_;
  floe::runtime::Publisher<floe_msgs::plan_t> stp_plan_out_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<StpProcess>(
      argc, argv, "floe-stp", "Short-term planner (Ipopt, 5 Hz): the safe planner reference that floe-control tracks.");
}
