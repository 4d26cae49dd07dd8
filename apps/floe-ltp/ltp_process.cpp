// floe-ltp: the long-term planner (paper Sections 3.2, 4.5).
//
//   ltp:
//     rate: 0.5                # Hz = 1 / T_ltp
//     steps: 20                # N_ltp (step length 1 / rate)
//     weights: {variance: 1000, mean_gain: 5, mean_exponent: 0.7, input: [1, 1, 1]}
//                              # Q = diag(variance, mean_gain n^mean_exponent), R = diag(input)
//     guesses: 8               # alternative starts (planning/multistart.hpp), besides the warm start
//     warm_start: primal       # off | primal | primal_dual: start 0 from the plan in force (planners.hpp)
//     alternatives_per_call: 1 # of them solved per call, round-robin (0: all every call)
//     threads: 2               # starts solved in parallel (results do not depend on it)
//     latency: 0               # s: a plan posed at t is valid from t + latency (lockstep);
//                              # realtime: from the moment it is ready
//     nice: 0                  # realtime: raise this process's niceness to this (0..19; 0: as started)
//     solver: {...}            # runtime::load_solver_options
//   planner: {...}             # kind (adaptive | lawnmower), bounds, clearance (shared with floe-stp)
//   gp: {...}                  # the replica's options must be the master's (runtime/gp_link.hpp)
//   ltp.faults: {drop_gp_messages: [3, 4]}   # fault injection (tests): ignore those GP_MODEL messages
//
// Every T_ltp it runs one cycle of planning::LtpSession (ltp_session.hpp: the
// LTP with the exploitation weight schedule, multistart, the previous plan or
// the fallback kept in force on failure; or the lawnmower survey) from the
// planner state (ltp_start_state: floe-stp's latest, advanced to now; the
// vehicle's own pose before the STP has spoken), on the GP replica (GP_MODEL;
// the prior alone until the first snapshot), the ice draft t_ice = z - a_ice
// of the latest DVL reading and the known ridges, and publishes LTP_PLAN.
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <sys/resource.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <set>

#include "floe/gp/config.hpp"
#include "floe/planning/config.hpp"
#include "floe/planning/ltp_session.hpp"
#include "floe/planning/model.hpp"
#include "floe/planning/planners.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/planner_link.hpp"
#include "floe/runtime/process.hpp"

namespace {

namespace channels = floe::runtime::channels;
using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::seconds_to_utime;
using floe::runtime::utime_to_seconds;

class LtpProcess : public Process {
 public:
  explicit LtpProcess(const ProcessContext& ctx) : Process(ctx) {
    floe::runtime::load_planner_settings(document().optional_section("planner"), settings_);
    floe::runtime::apply_box_margin(document(), settings_);  // position bounds inside world.box
    floe::gp::load_gp_config(document().optional_section("gp"), gp_config_);
    auto r = section();
    floe::planning::LtpConfig config;
    floe::planning::load_ltp_config(r, config);  // every key of the block
    const std::int64_t period = floe::runtime::period_for_rate(r, "rate", config.rate, run_config().clock);
    latency_s_ = config.latency;
    if (!lockstep() && config.nice > 0) lower_priority(config.nice);
    drop_gp_.insert(config.drop_gp_messages.begin(), config.drop_gp_messages.end());
    const floe::planning::SolverOptions options = floe::runtime::process_solver_options(config.solver, lockstep());
    std::optional<floe::planning::LawnmowerSpec> lawnmower;
    if (settings_.kind == floe::runtime::PlannerKind::Lawnmower) lawnmower = settings_.lawnmower;
    try {
      session_ = std::make_unique<floe::planning::LtpSession>(options, config.planner, config.horizon(), config.weights,
                                                               lawnmower);
    } catch (const std::invalid_argument& e) {
      throw floe::core::ConfigError(r.file() + ": planner.lawnmower: expected a valid survey, got: " + e.what());
    }
    replica_ = std::make_unique<floe::runtime::GpReplica>(gp_config_.options);
    prior_only_ = floe::gp::make_gp(gp_config_);

    subscribe(channels::kVehicleState, [this](const floe_msgs::vehicle_state_t& m) {
      vehicle_ = floe::planning::State(m.eta[0], m.eta[1], m.eta[2], m.eta[4], m.eta[5]);
    });
    subscribe(channels::kPlannerReference, [this](const floe_msgs::planner_reference_t& m) {
      floe::planning::PlannerStateSample s;
      s.t = utime_to_seconds(m.utime);
      for (int i = 0; i < 5; ++i) s.state[i] = m.state[i];
      s.input = floe::planning::Input(m.input[0], m.input[1], m.input[2]);
      planner_state_ = s;
    });
    subscribe(channels::kIceAltitude, [this](const floe_msgs::ice_altitude_t& m) {
      if (floe::runtime::usable_ice_reading(m)) ice_ = m;  // a non-finite reading keeps the last good one
    });
    subscribe(channels::kRidgeDetections, [this](const floe_msgs::ridge_detections_t& m) { ridges_ = m; });
    subscribe(channels::kGpModel, [this](const floe_msgs::gp_model_t& m) {
      if (drop_gp_.count(gp_messages_++)) {
        warn("fault injection: GP_MODEL message " + std::to_string(gp_messages_ - 1) + " dropped");
        return;
      }
      if (!replica_->apply(m)) {
        warn("gp replica: " + replica_->last_problem() + "; asking floe-gp for a snapshot");
        snapshot_wanted_ = true;
      }
    });
    ltp_plan_out_ = publishes(channels::kLtpPlan);
    add_task("ltp", config.rate, period, [this](std::int64_t t) { plan(t); });
    // A replica that missed a message, or has none yet, asks for a snapshot at
    // once (at the STP's rate), so the LTP plans on the prior for less than
    // one of its periods.
    gp_request_out_ = publishes(channels::kGpRequest);
    const std::int64_t tick = run_config().clock.tick_us();
    const std::int64_t sync_period = lockstep() ? ((200000 + tick - 1) / tick) * tick : 200000;  // 0.2 s on the tick grid
    add_task("gp_sync", 1e6 / static_cast<double>(sync_period), sync_period,
             [this](std::int64_t t) { request_snapshot(t); });
  }

 private:
  // Realtime: the LTP's solves are CPU bursts of up to its wall bound with a
  // deadline of a whole period (2 s), while floe-sim and floe-control run
  // every tick and floe-stp every 0.2 s, in the same session (one autogroup
  // of the kernel's scheduler). Raised niceness lets them preempt the LTP.
  // Set on this thread before any solver or GP thread starts, which inherit
  // it; raising niceness needs no privilege, and a process started nicer
  // keeps its own.
  void lower_priority(int nice) {
    errno = 0;
    const int current = getpriority(PRIO_PROCESS, 0);
    if (errno != 0 || current >= nice) return;
    if (setpriority(PRIO_PROCESS, 0, nice) != 0)
      warn("ltp.nice: cannot set niceness " + std::to_string(nice) + ": " + std::strerror(errno));
  }

  void request_snapshot(std::int64_t t) {
    // Still no model half a second in: floe-gp's first snapshot (t = 0) was
    // lost, and no delta comes to show it before the first sample; ask until one arrives.
    const bool none_yet = !replica_->ready() && utime_to_seconds(t) >= 0.5;
    if (!snapshot_wanted_ && !none_yet) return;
    snapshot_wanted_ = false;
    floe_msgs::gp_request_t m{};
    m.utime = t;
    m.requester = name();
    m.have_version = replica_->ready() ? static_cast<std::int64_t>(replica_->model().version()) : -1;
    gp_request_out_.publish(m);
  }

  void plan(std::int64_t t) {
    const double ts = utime_to_seconds(t);
    const auto eta = floe::planning::ltp_start_state(ts, planner_state_, vehicle_);
    if (!eta) return;
    const floe::gp::GaussianProcess& gp = replica_->ready() ? replica_->model() : prior_only_;
    const floe::planning::LtpCycleResult result =
        session_->plan(ts, *eta, gp, floe::runtime::make_constraints(settings_, ice_, ridges_));

    floe_msgs::plan_t m = floe::runtime::to_message(result.plan, "ltp");
    m.status = result.source == floe::planning::PlanSource::Fallback
                   ? static_cast<std::int8_t>(floe_msgs::plan_t::FALLBACK)
                   : floe::runtime::status_code(result.status);
    m.in_force_is_new = result.source == floe::planning::PlanSource::Solve;
    m.iterations = result.iterations;
    m.solve_time_s = result.solve_time_s;
    m.winning_start = result.winner;
    m.num_starts = result.num_starts;
    m.objective = result.objective;
    m.max_constraint_violation = result.max_violation;
    m.message = result.message;
    if (result.source != floe::planning::PlanSource::Solve) {
      const double pos[3] = {(*eta)[0], (*eta)[1], (*eta)[2]};
      publish_event(floe_msgs::mission_event_t::PLANNER_FAILURE, floe_msgs::mission_event_t::SEV_WARNING,
                    "ltp: " + std::string(floe::planning::to_string(result.source)) + " in force: " + result.message,
                    0.0, pos);
    }
    m.seq = seq_++;
    m.gp_samples = static_cast<std::int32_t>(gp.size());
    m.gp_version = replica_->ready() ? static_cast<std::int64_t>(gp.version()) : 0;
    m.gp_checksum = replica_->ready() ? floe::runtime::model_checksum(gp) : 0;
    // In realtime the plan is usable once it exists; in lockstep after the configured latency.
    m.valid_from_utime = t + seconds_to_utime(lockstep() ? latency_s_ : m.solve_time_s * run_config().clock.time_warp);
    ltp_plan_out_.publish(m);
  }

  floe::runtime::PlannerSettings settings_;
  floe::gp::GpConfig gp_config_;
  double latency_s_ = 0.0;
  std::unique_ptr<floe::planning::LtpSession> session_;
  std::unique_ptr<floe::runtime::GpReplica> replica_;
  floe::gp::GaussianProcess prior_only_;
  std::optional<floe::planning::State> vehicle_;
  std::optional<floe::planning::PlannerStateSample> planner_state_;
  std::optional<floe_msgs::ice_altitude_t> ice_;
  std::optional<floe_msgs::ridge_detections_t> ridges_;
  std::set<std::int64_t> drop_gp_;
  std::int64_t gp_messages_ = 0;
  std::int64_t seq_ = 0;
  floe::runtime::Publisher<floe_msgs::plan_t> ltp_plan_out_;
  bool snapshot_wanted_ = false;
  floe::runtime::Publisher<floe_msgs::gp_request_t> gp_request_out_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<LtpProcess>(
      argc, argv, "floe-ltp", "Long-term planner (Ipopt, GP exploration/exploitation, every T_ltp) or the lawnmower baseline.");
}
