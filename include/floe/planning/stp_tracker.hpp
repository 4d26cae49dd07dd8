// StpTracker: what floe-stp does between and around its solves (paper
// Section 3.3, Remark 1), as a library class that needs no bus.
//
// Every call of step(t, vehicle, constraints), t in mission seconds:
//  1. the LTP plans added with add_ltp_plan whose valid_from <= t come into
//     force (the latest of them is the reference);
//  2. the continuous planner state eta_check(t) advances with the STP input
//     that was in force since the previous call:
//       eta_check' = f_c(eta_check, nu_stp)   (one RK4 step over [t_prev, t]);
//     the first call starts it at the vehicle's pose;
//  3. the lead rule (apply_lead_rule, planners.hpp) pulls eta_check back
//     toward the vehicle when it leads by more than max_lead (m), no farther
//     than keeps the rest of the plan in force feasible;
//  4. the STP (eq. 6; with the input-rate penalty from nu_stp when
//     settings.input_rate != 0) is solved from eta_check tracking the LTP plan in force
//     (before the first LTP plan: straight ahead at the lowest speed; once the
//     plan in force is older than ltp_max_age - a hung or silent LTP - the
//     safe fallback sequence from eta_check, fallback.hpp, never the plan
//     tracked past its age), by
//     StpPlanner, which keeps the rest of its last feasible solution or the
//     safe fallback in force when a solve fails;
//  5. the first input of the plan in force becomes nu_stp, the rest of it the
//     continuation the next lead rule keeps feasible.
// Inputs: the vehicle's pose as a planner State [x, y, z, theta, psi] (NED m,
// rad), the constraints the planners use now. Outputs: StpCycle. Throws only
// what StpPlanner throws (Ipopt setup errors).
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <optional>

#include "floe/planning/planners.hpp"

namespace floe::planning {

struct StpTrackerSettings {
  int steps = 10;                               // N_stp
  double dt = 0.2;                              // s, T_stp (the step length is the period)
  Eigen::Vector3d tracking{1.0, 1.0, 1.0};      // diag Gamma
  Eigen::Vector3d input_rate = Eigen::Vector3d::Zero();  // diag S of the input-rate penalty (nu_{-1}: nu_stp)
  double max_lead = 4.0;                        // m, the lead rule's sphere radius
  // s: an LTP plan this long after its start (t0) is stale; the process sets
  // it from the LTP's rate (core/input_age.hpp default_max_age). Infinite: never.
  double ltp_max_age = std::numeric_limits<double>::infinity();
};

struct StpCycle {
  State state = State::Zero();   // eta_check(t) the STP planned from (after the lead rule)
  Input input = Input::Zero();   // nu_stp: the input in force from t
  LeadRuleResult lead;           // what the lead rule did this cycle
  StpStepResult result;          // the STP planner's answer (plan in force, source, solve)
};

// The STP's reference at t (step 4 above): the LTP plan in force from its
// offset t - t0; the safe fallback from `state` when that plan is stale; and
// before any LTP plan, straight ahead at the lowest speed.
StpReference stp_reference(double t, const std::optional<Plan>& ltp_plan, bool stale, const State& state,
                           const Constraints& constraints, const StpTrackerSettings& settings);

class StpTracker {
 public:
  StpTracker(SolverOptions options, StpTrackerSettings settings, StpPlannerSettings planner = {});

  // An LTP plan that comes into force at valid_from (mission s). Plans are
  // taken in the order added.
  void add_ltp_plan(Plan plan, double valid_from);
  StpCycle step(double t, const State& vehicle, const Constraints& constraints);

  const StpTrackerSettings& settings() const { return settings_; }
  const std::optional<Plan>& ltp_plan() const { return ltp_; }
  // Counters since the start: cycles the lead rule pulled the state back, of
  // them held farther than max_lead for feasibility, and solves under ice recovery.
  std::int64_t lead_pulls() const { return lead_pulls_; }
  std::int64_t lead_held_off() const { return lead_held_off_; }
  std::int64_t ice_recoveries() const { return ice_recoveries_; }
  // True while the LTP plan in force is past ltp_max_age (the STP tracks the safe fallback).
  bool ltp_stale() const { return ltp_stale_; }

 private:
  StpTrackerSettings settings_;
  StpPlanner planner_;
  std::deque<std::pair<double, Plan>> pending_;  // (valid_from, plan), in arrival order
  std::optional<Plan> ltp_;
  std::optional<State> state_;
  Input input_ = Input(2.0, 0.0, 0.0);
  double t_prev_ = 0.0;
  InputMatrix continuation_;  // the plan in force after its first input (3 x N-1)
  std::int64_t lead_pulls_ = 0;
  std::int64_t lead_held_off_ = 0;
  std::int64_t ice_recoveries_ = 0;
  bool ltp_stale_ = false;
};

}  // namespace floe::planning
