// floe-ltp: the long-term planner (paper Sections 3.2, 4.5).
//
//   ltp:
//     rate: 0.5                # Hz = 1 / T_ltp
//     steps: 20                # N_ltp (step length 1 / rate)
//     weights: {variance: 1000, mean_gain: 5, mean_exponent: 0.7, input: [1, 1, 1]}
//                              # Q = diag(variance, mean_gain n^mean_exponent), R = diag(input)
//     guesses: 8               # alternative starts (planning/multistart.hpp), besides the warm start
//     alternatives_per_call: 1 # of them solved per call, round-robin (0: all every call)
//     threads: 2               # starts solved in parallel (results do not depend on it)
//     latency: 0               # s: a plan posed at t is valid from t + latency (lockstep);
//                              # realtime: from the moment it is ready
//     solver: {...}            # runtime::load_solver_options
//   planner: {...}             # kind (adaptive | lawnmower), bounds, clearance (shared with floe-stp)
//   gp: {...}                  # the replica's options must be the master's (runtime/gp_link.hpp)
//   ltp.faults: {drop_gp_messages: [3, 4]}   # fault injection (tests): ignore those GP_MODEL messages
//
// Every T_ltp it poses the LTP from the latest planner state eta_check
// (PLANNER_REFERENCE, advanced to now with its input; the vehicle's own state
// before the STP has spoken), the GP replica (GP_MODEL; the prior alone until
// the first snapshot), the ice draft t_ice = z - a_ice of the latest DVL
// reading and the known ridges, with the exploitation weight
// mean_gain n^mean_exponent, n the samples in the model. A failed,
// infeasible or late solve never blanks the plan: the previous plan stays in
// force, shifted, and the failure is published (plan status, mission event).
// With planner.kind = lawnmower the plan follows the survey instead.
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <cmath>
#include <memory>
#include <optional>
#include <set>

#include "floe/gp/config.hpp"
#include "floe/planning/config.hpp"
#include "floe/planning/lawnmower.hpp"
#include "floe/planning/model.hpp"
#include "floe/planning/planners.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/planner_link.hpp"
#include "floe/runtime/process.hpp"

namespace {

using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::seconds_to_utime;
using floe::runtime::utime_to_seconds;

class LtpProcess : public Process {
 public:
  explicit LtpProcess(const ProcessContext& ctx) : Process(ctx) {
    floe::runtime::load_planner_settings(document().optional_section("planner"), settings_);
    floe::runtime::GpProcessSettings gp_process;
    floe::runtime::load_gp_block(document().optional_section("gp"), gp_config_, gp_process);
    auto r = section();
    double rate = 0.5;
    const std::int64_t period = floe::runtime::read_rate(r, "rate", rate, run_config().clock);
    r.optional("steps", steps_, floe::core::int_in_range(1, 1000));
    auto w = r.optional_section("weights");
    w.optional("variance", w_var_, floe::core::nonnegative());
    w.optional("mean_gain", mean_gain_, floe::core::nonnegative());
    w.optional("mean_exponent", mean_exponent_, floe::core::in_range(0.0, 5.0));
    w.optional("input", w_input_);
    w.finish();
    r.optional("latency", latency_s_, floe::core::in_range(0.0, 100.0));
    auto faults = r.optional_section("faults");  // fault injection for tests
    std::vector<double> drop;
    faults.optional("drop_gp_messages", drop);    // indices (0-based) of GP_MODEL messages to ignore
    for (const double d : drop) drop_gp_.insert(static_cast<std::int64_t>(d));
    faults.finish();
    floe::planning::SolverOptions options;
    floe::runtime::load_process_solver_options(r.optional_section("solver"), lockstep(), options);
    options.clock = floe::runtime::wall_clock_seconds;
    floe::planning::LtpPlannerSettings ltp_settings;
    floe::planning::load_ltp_planner_settings(r, ltp_settings);  // guesses, warm_start, ...; finishes the block
    dt_ = 1.0 / rate;
    try {
      if (settings_.kind == floe::runtime::PlannerKind::Lawnmower)
        lawnmower_ = std::make_unique<floe::planning::LawnmowerPlanner>(settings_.lawnmower);
    } catch (const std::invalid_argument& e) {
      throw floe::core::ConfigError(r.file() + ": planner.lawnmower: expected a valid survey, got: " + e.what());
    }
    planner_ = std::make_unique<floe::planning::LtpPlanner>(options, ltp_settings);
    replica_ = std::make_unique<floe::runtime::GpReplica>(gp_config_.options);
    prior_only_ = floe::gp::make_gp(gp_config_);

    subscribe<floe_msgs::vehicle_state_t>("VEHICLE_STATE", [this](const floe_msgs::vehicle_state_t& m) { vehicle_ = m; });
    subscribe<floe_msgs::planner_reference_t>("PLANNER_REFERENCE",
                                              [this](const floe_msgs::planner_reference_t& m) { reference_ = m; });
    subscribe<floe_msgs::ice_altitude_t>("ICE_ALTITUDE", [this](const floe_msgs::ice_altitude_t& m) { ice_ = m; });
    subscribe<floe_msgs::ridge_detections_t>("RIDGE_DETECTIONS",
                                             [this](const floe_msgs::ridge_detections_t& m) { ridges_ = m; });
    subscribe<floe_msgs::gp_model_t>("GP_MODEL", [this](const floe_msgs::gp_model_t& m) {
      if (drop_gp_.count(gp_messages_++)) {
        warn("fault injection: GP_MODEL message " + std::to_string(gp_messages_ - 1) + " dropped");
        return;
      }
      if (!replica_->apply(m)) warn("gp replica: " + replica_->last_problem());
    });
    publishes<floe_msgs::plan_t>("LTP_PLAN");
    add_task("ltp", rate, period, [this](std::int64_t t) { plan(t); });
  }

 private:
  // The planner state at mission time t.
  std::optional<floe::planning::State> planner_state(double t) const {
    if (reference_) {
      floe::planning::State eta;
      for (int i = 0; i < 5; ++i) eta[i] = reference_->state[i];
      const floe::planning::Input nu(reference_->input[0], reference_->input[1], reference_->input[2]);
      const double age = t - utime_to_seconds(reference_->utime);
      return age > 0 ? floe::planning::rk4_step(eta, nu, age) : eta;
    }
    if (vehicle_)
      return floe::planning::State(vehicle_->eta[0], vehicle_->eta[1], vehicle_->eta[2], vehicle_->eta[4], vehicle_->eta[5]);
    return std::nullopt;
  }

  void plan(std::int64_t t) {
    const double ts = utime_to_seconds(t);
    const auto eta = planner_state(ts);
    if (!eta) return;
    const floe::planning::Constraints constraints = floe::runtime::make_constraints(settings_, ice_, ridges_);
    const floe::planning::Horizon horizon{steps_, dt_};
    const floe::gp::GaussianProcess& gp = replica_->ready() ? replica_->model() : prior_only_;

    floe_msgs::plan_t m{};
    if (lawnmower_) {
      const floe::planning::Plan p = lawnmower_->plan(*eta, ts, constraints, horizon);
      m = floe::runtime::to_message(p, "ltp");
      m.status = floe_msgs::plan_t::SOLVED;
      m.in_force_is_new = true;
      m.objective = 0.0;
      m.max_constraint_violation = constraints.max_violation(p.inputs, p.states);
      m.num_starts = 0;
      m.message = "lawnmower waypoint " + std::to_string(lawnmower_->current_waypoint());
      previous_ = p;
    } else {
      floe::planning::LtpProblem problem;
      problem.gp = gp;
      problem.state = *eta;
      problem.constraints = constraints;
      problem.horizon = horizon;
      problem.weights.variance = w_var_;
      problem.weights.mean = mean_gain_ * std::pow(static_cast<double>(gp.size()), mean_exponent_);
      problem.weights.input = Eigen::Vector3d(w_input_[0], w_input_[1], w_input_[2]);
      const floe::planning::LtpPlanResult result = planner_->plan(problem, ts, previous_);
      m = floe::runtime::to_message(result.plan, "ltp");
      const bool fresh = result.source == floe::planning::PlanSource::Solve;
      m.status = result.source == floe::planning::PlanSource::Fallback
                     ? static_cast<std::int8_t>(floe_msgs::plan_t::FALLBACK)
                     : floe::runtime::status_code(result.status);
      m.in_force_is_new = fresh;
      m.iterations = result.total_iterations;
      m.solve_time_s = result.total_time_s;
      m.winning_start = result.winner;
      m.num_starts = static_cast<std::int32_t>(result.starts.size());
      m.objective = floe::planning::ltp_objective(problem, result.plan.inputs, result.plan.states);
      m.max_constraint_violation = constraints.max_violation(result.plan.inputs, result.plan.states);
      m.message = fresh ? result.winner_name : result.message;
      previous_ = result.plan;
      if (!fresh) {
        const double pos[3] = {(*eta)[0], (*eta)[1], (*eta)[2]};
        publish_event(floe_msgs::mission_event_t::PLANNER_FAILURE, floe_msgs::mission_event_t::SEV_WARNING,
                      "ltp: " + std::string(floe::planning::to_string(result.source)) + " in force: " + result.message,
                      0.0, pos);
      }
    }
    m.seq = seq_++;
    m.gp_samples = static_cast<std::int32_t>(gp.size());
    m.gp_version = replica_->ready() ? static_cast<std::int64_t>(gp.version()) : 0;
    m.gp_checksum = replica_->ready() ? floe::runtime::model_checksum(gp) : 0;
    // In realtime the plan is usable once it exists; in lockstep after the configured latency.
    m.valid_from_utime = t + seconds_to_utime(lockstep() ? latency_s_ : m.solve_time_s * run_config().clock.time_warp);
    publish("LTP_PLAN", m);
  }

  floe::runtime::PlannerSettings settings_;
  floe::gp::GpConfig gp_config_;
  int steps_ = 20;
  double w_var_ = 1000.0, mean_gain_ = 5.0, mean_exponent_ = 0.7;
  std::array<double, 3> w_input_{1.0, 1.0, 1.0};
  double latency_s_ = 0.0;
  double dt_ = 2.0;
  std::unique_ptr<floe::planning::LtpPlanner> planner_;
  std::unique_ptr<floe::planning::LawnmowerPlanner> lawnmower_;
  std::unique_ptr<floe::runtime::GpReplica> replica_;
  floe::gp::GaussianProcess prior_only_;
  std::optional<floe_msgs::vehicle_state_t> vehicle_;
  std::optional<floe_msgs::planner_reference_t> reference_;
  std::optional<floe_msgs::ice_altitude_t> ice_;
  std::optional<floe_msgs::ridge_detections_t> ridges_;
  std::optional<floe::planning::Plan> previous_;
  std::set<std::int64_t> drop_gp_;
  std::int64_t gp_messages_ = 0;
  std::int64_t seq_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<LtpProcess>(
      argc, argv, "floe-ltp", "Long-term planner (Ipopt, GP exploration/exploitation, every T_ltp) or the lawnmower baseline.");
}
