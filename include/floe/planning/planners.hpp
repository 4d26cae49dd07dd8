// The planners as the processes use them: pure library code, no LCM, no
// clocks (mission time `t` is passed in, in seconds).
//
// LtpPlanner (paper Section 3.2): every call solves the LTP from a set of
// starts - the previous plan shifted to `t` (warm start) first, then the
// configured guesses (multistart.hpp) - and keeps the best feasible one.
// A failed, infeasible or late solve never blanks the plan: the previous
// plan stays in force, shifted to `t` (padded at its end with the safe
// fallback inputs, fallback.hpp), and the failure is reported.
//
// StpPlanner (paper Section 3.3): every call solves the STP. On failure it
// uses the rest of its last feasible solution (from the step that `t` has
// reached), and when that runs out the safe fallback sequence from the
// current state - never the unconstrained reference.
#pragma once

#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "floe/planning/fallback.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/problem.hpp"
#include "floe/planning/solver.hpp"

namespace floe::planning {

// A plan in mission time: inputs nu_0.. applied from t0, t0 + dt, ...
struct Plan {
  double t0 = 0.0;                // s, mission time of initial_state
  double dt = 2.0;                // s
  State initial_state = State::Zero();  // eta_0 at t0
  InputMatrix inputs;             // 3 x N
  StateMatrix states;             // 5 x N, eta_1..eta_N (the inputs rolled out from initial_state)
  int steps() const { return static_cast<int>(inputs.cols()); }
};

// The plan from step `shift` on, starting at t0 + shift dt, with the same
// number of steps: the missing tail is the safe fallback from the plan's
// last state. shift <= 0 returns the plan unchanged.
Plan shift_plan(const Plan& plan, int shift, const Constraints& constraints, const FallbackSettings& fallback = {});

// Whole steps of `plan` elapsed at time t (floor, >= 0, a 1e-9 s tolerance).
int steps_elapsed(const Plan& plan, double t);

enum class PlanSource {
  Solve,     // a fresh feasible solve
  Previous,  // the previous plan (shifted), the solve failed
  Fallback,  // the safe fallback sequence (no feasible plan to fall back on)
};
const char* to_string(PlanSource source);

// How a planner in the loop starts a solve after a call whose solve
// succeeded (a fresh feasible plan): Off - cold, as the first call (LTP: the
// alternatives alone; STP: from the reference inputs); Primal - from the
// previous solution shifted to t (inputs; states rolled out from the new
// initial state), Ipopt's multipliers initialised as cold; PrimalDual - the
// same primal point with the previous solve's multipliers shifted alike
// (shift_multipliers) and Ipopt's warm_start_init_point with
// SolverOptions::warm. The first call, a call after a failed one, and a call
// whose ridges differ from the previous solve's (other constraint rows)
// start cold (LTP: Primal, when a previous plan is in force).
enum class WarmStart { Off, Primal, PrimalDual };
const char* to_string(WarmStart mode);

struct LtpPlannerSettings {
  int guesses = 8;                 // alternative starts incl. the default (multistart.hpp), >= 1: ranked_guesses
                                   // when solved together, initial_guesses when spread round-robin
  WarmStart warm_start = WarmStart::Primal;  // start 0 = the previous plan shifted to t (Off: no such start)
  // Spreading the starts over time: with a warm start, each call solves it
  // and only this many of the guesses, taken round-robin from call to call
  // (0: all of them every call). Without a warm start (the first call, or
  // after no plan could be kept) every guess is solved.
  int alternatives_per_call = 0;
  int alternatives_every = 1;      // ... on every this-many-th call only (the others solve the warm start alone)
  // With spread alternatives (a warm start, alternatives_per_call > 0): a
  // call's alternatives are solved after it returns, on a thread of their
  // own, instead of before, and the next call adds each feasible one,
  // shifted to its t like the warm start, as a start beside the warm start.
  // The call's latency is then the warm starts' alone (a cold alternative
  // takes 5-20 times as many iterations); an alternative competes one call
  // later, and from where the warm start is (the answer still does not
  // depend on timing: the next call waits for the alternative when it is
  // not done).
  bool background_alternatives = false;
  int threads = 1;                 // solve starts on this many threads (results do not depend on it)
  double feasibility_tol = 1e-6;   // max re-simulated violation of an accepted plan
  FallbackSettings fallback;
};

struct LtpPlanResult {
  Plan plan;                        // the plan in force from now on
  PlanSource source = PlanSource::Fallback;
  SolveStatus status = SolveStatus::Error;  // of the best start (the winner's, or the least bad one's)
  int winner = -1;                  // index into starts, -1: none feasible
  std::string winner_name;
  std::vector<StartReport> starts;
  int total_iterations = 0;         // incl. the background alternatives joined by this call
  double total_time_s = 0.0;        // the starts' solve_time_s (the longest thread's when in parallel)
  std::string message;              // why the previous plan or the fallback is in force
};

class LtpPlanner {
 public:
  LtpPlanner(SolverOptions options, LtpPlannerSettings settings = {});
  // `problem.state` is the planner state at time t; `previous` the plan in
  // force (none at the start of a mission). Without problem.previous_input the
  // input-rate penalty (weights.input_rate) starts from the input `previous`
  // had in force just before t.
  LtpPlanResult plan(const LtpProblem& problem, double t, const std::optional<Plan>& previous);
  // A caller that finds a result late (realtime: it arrived after its
  // deadline) turns it into the previous plan kept in force.
  static LtpPlanResult reject_late(const LtpPlanResult& late, double t, const std::optional<Plan>& previous,
                                   const Constraints& constraints, const LtpPlannerSettings& settings = {});

 private:
  std::vector<std::unique_ptr<NlpSolver>> solvers_;  // one per thread
  LtpPlannerSettings settings_;
  std::size_t rotation_ = 0;  // next guess of the round-robin
  std::size_t warm_calls_ = 0;
  // The multipliers of the plan this planner last put in force by a solve
  // (PrimalDual), with what they belong to; reset by a call without one.
  struct Duals {
    double t0 = 0.0;
    std::vector<Ridge> ridges;
    Multipliers multipliers;
  };
  std::optional<Duals> duals_;
  // background_alternatives: the solver of the alternatives, and the ones
  // running (declared after it: destroying them waits for the thread).
  std::unique_ptr<NlpSolver> background_solver_;
  struct Background {
    std::vector<InitialGuess> guesses;   // solved in order
    double t0 = 0.0;                     // the call's t and planner state
    State state = State::Zero();
    double dt = 2.0;
    std::future<std::vector<Solution>> solutions;
  };
  std::optional<Background> background_;
};

struct StpPlannerSettings {
  double feasibility_tol = 1e-6;
  // The STP objective is >= 0 and 0 only at the reference: when the
  // reference inputs (within their bounds) roll out feasibly, they ARE the
  // optimum, and Ipopt is not called (the solution has 0 iterations).
  bool certify_reference = true;
  // Solve under ice recovery (problem.hpp, ice_recovery_bounds) when the
  // state starts above the ice margin, instead of failing over to the rest of
  // the last solution or the fallback. floe-stp turns it on (stp.ice_recovery);
  // off here so the library solves the spec's problem as written.
  bool ice_recovery = false;
  // Off: every solve from the reference inputs (the spec's STP guess).
  WarmStart warm_start = WarmStart::Off;
  FallbackSettings fallback;
};

struct StpStepResult {
  Plan plan;                        // inputs to apply from t (plan.inputs.col(0) now)
  PlanSource source = PlanSource::Fallback;
  Solution solution;                // this call's solve
  std::string message;
  double ice_recovery_m = 0.0;      // > 0: solved under ice recovery, by this much (m) at most below z_min()
};

class StpPlanner {
 public:
  StpPlanner(SolverOptions options, StpPlannerSettings settings = {});
  StpStepResult step(const StpProblem& problem, double t);
  const std::optional<Plan>& last_feasible() const { return last_; }
  // The next step may start warm (warm_start on, the previous call solved).
  bool has_warm_start() const { return warm_.has_value(); }
  // Forgets the last feasible solution and the warm start.
  void reset() {
    last_.reset();
    warm_.reset();
  }

 private:
  NlpSolver solver_;
  StpPlannerSettings settings_;
  std::optional<Plan> last_;
  // The previous call's fresh plan, its multipliers and ridges, when that
  // call solved (warm_start); none after a failed call.
  struct WarmPoint {
    Plan plan;
    std::vector<Ridge> ridges;
    Multipliers multipliers;
  };
  std::optional<WarmPoint> warm_;
};

// The lead rule (floe-stp): when the vehicle cannot keep up, the planner
// state eta_check is pulled back toward the vehicle so the reference never runs
// away. Plain rule: onto the sphere of radius max_lead around the vehicle
// position (pitch and heading kept). But the vehicle may lag on the wrong side
// of a constraint (outside a turn that skirts a ridge, for instance), and a
// pulled-back state inside the planners' margin makes the next STP infeasible
// (a solve cannot leave a ridge margin within one step). So the pulled-back
// state must keep `continuation` - the rest of the plan in force, applied from
// it with step dt - within `constraints` (max_violation <= tolerance); when the
// sphere point does not, the state stops on the segment from the sphere point
// back to eta_check at the point nearest the vehicle that does (bisection,
// eta_check itself qualifying). When eta_check does not qualify either (a
// constraint moved onto it) the sphere point is used, as the plain rule.
// An empty continuation checks the state itself (max_state_violation).
// The sphere point is first clamped into the position bounds (x, y, z), so
// a vehicle that ran wide past a bound does not drag the planner state out.
struct LeadRuleResult {
  State state = State::Zero();  // the planner state to plan from
  double lead = 0.0;            // |p_check - p_vehicle| after the rule (m)
  bool pulled = false;          // the state moved toward the vehicle
  bool held_off = false;        // it stopped farther than max_lead from the vehicle, for feasibility
};
LeadRuleResult apply_lead_rule(const State& planner_state, const Eigen::Vector3d& p_vehicle, double max_lead,
                               const Constraints& constraints, const InputMatrix& continuation, double dt,
                               double tolerance = 1e-6);

}  // namespace floe::planning
