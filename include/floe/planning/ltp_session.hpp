// LtpSession: what floe-ltp does every T_ltp (paper Sections 3.2, 4.5), as a
// library class that needs no bus.
//
// plan(t, eta, gp, constraints), t in mission seconds, eta the planner state
// at t (ltp_start_state), poses the LTP
//   max sum_k w_var V(p_k)^2 + w_mean(n) m(p_k)^2 - nu_k^T R nu_k
// over the horizon with the exploitation weight w_mean(n) = mean_gain n^mean_exponent
// (exploitation_weight, n the samples in the GP) and solves it with
// LtpPlanner (warm start from the plan in force, alternative starts), or, for
// the lawnmower baseline, follows the survey. The returned plan is in force
// from then on and is the next call's previous plan: a failed, infeasible or
// late solve never blanks it (LtpPlanner keeps the previous plan, shifted, or
// the safe fallback in force).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "floe/gp/gaussian_process.hpp"
#include "floe/planning/lawnmower.hpp"
#include "floe/planning/planners.hpp"

namespace floe::planning {

// The paper's exploitation weight schedule w_mean(n) = gain n^exponent (n
// samples in the model; the mission's 5 n^0.7).
double exploitation_weight(double gain, double exponent, std::size_t samples);

struct LtpWeightSchedule {
  LtpObjective objective = LtpObjective::Paper;
  double level_set = 0.0;                // w_level (Bloom)
  double level = 1.0;                    // hotspot level (Bloom)
  double variance = 1000.0;              // w_var
  double mean_gain = 5.0;                // w_mean(n) = mean_gain n^mean_exponent
  double mean_exponent = 0.7;
  Eigen::Vector3d input{1.0, 1.0, 1.0};  // diag R
  Eigen::Vector3d input_rate = Eigen::Vector3d::Zero();  // diag S of the input-rate penalty (problem.hpp)
  LtpWeights at(std::size_t samples) const;
};

// The STP's latest planner state, as floe-stp published it at time t (s).
struct PlannerStateSample {
  double t = 0.0;
  State state = State::Zero();
  Input input = Input::Zero();  // the STP input in force from t
};

// The state the LTP plans from at time t: the STP's planner state advanced
// to t with the input in force (one RK4 step over its age), or, before the
// STP has spoken, the vehicle's own pose; none before either is known.
std::optional<State> ltp_start_state(double t, const std::optional<PlannerStateSample>& planner_state,
                                     const std::optional<State>& vehicle);

struct LtpCycleResult {
  Plan plan;                                 // in force from now on
  PlanSource source = PlanSource::Fallback;
  SolveStatus status = SolveStatus::Error;   // of the winning (or least bad) start; Solved for the lawnmower
  int iterations = 0;                        // over all starts
  double solve_time_s = 0.0;                 // sum over the starts (wall s; 0 for the lawnmower)
  int winner = -1;                           // winning start, -1: none; 0 for the lawnmower
  int num_starts = 0;                        // starts solved (0 for the lawnmower)
  double objective = 0.0;                    // of the plan in force (the winner's, from its solve; 0 for the lawnmower)
  double max_violation = 0.0;                // of the plan in force, re-simulated
  std::string message;                       // winning start's name, why an older plan is in force, or the waypoint
};

class LtpSession {
 public:
  // With `lawnmower` the session follows that survey instead of solving the LTP.
  LtpSession(SolverOptions options, LtpPlannerSettings settings, Horizon horizon, LtpWeightSchedule weights,
             std::optional<LawnmowerSpec> lawnmower = std::nullopt);

  LtpCycleResult plan(double t, const State& eta, const floe::gp::GaussianProcess& gp, const Constraints& constraints);
  const std::optional<Plan>& plan_in_force() const { return previous_; }

 private:
  LtpPlanner planner_;
  std::unique_ptr<LawnmowerPlanner> lawnmower_;
  Horizon horizon_;
  LtpWeightSchedule weights_;
  std::optional<Plan> previous_;
};

}  // namespace floe::planning
