// Multistart against the LTP's local optima (paper Section 3.2: the
// GP reward makes the NLP strongly non-convex).
//
// A start is an input sequence nu_0..nu_{N-1}; each is solved from its own
// starting point (inputs clamped, rolled out, states clamped) and the
// feasible solution (is_feasible) with the lowest objective wins; ties go to
// the earlier start, so the result is deterministic.
//
// floe plan --multistart, and LtpPlanner when it solves all its guesses at
// once, take them from ranked_guesses() below: a fixed head, then the steered
// guesses whose rollouts score best. initial_guesses() is the fixed list,
// which LtpPlanner rotates through when it spreads the guesses over calls
// (planners.hpp); in order (dpsi: heading change,
// right = +psi = starboard; pitch: nose up > 0 climbs, nose down < 0 dives,
// held for half the horizon then levelled):
//   default          [u_lo, 0, 0] (the spec's single-start guess)
//   right90, left90  turn at up to the rate bound by +-90 deg, then straight
//   dive, climb      pitch to 3/4 of the pitch bound for N/2 steps, level
//   right180, left45_climb, right45_dive   (the first eight)
//   left180, left45_dive, right45_climb
//   s_right, s_left  S-turns: +-r_max/2 sin(2 pi k / N)
//   right135, left135
// and past those, seeded random smooth sequences (random_smooth_inputs).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "floe/planning/problem.hpp"
#include "floe/planning/solver.hpp"

namespace floe::planning {

struct InitialGuess {
  InitialGuess() = default;
  InitialGuess(std::string name_, InputMatrix inputs_, Multipliers duals_ = {})
      : name(std::move(name_)), inputs(std::move(inputs_)), duals(std::move(duals_)) {}
  std::string name;
  InputMatrix inputs;  // 3 x N
  // Multipliers for a primal-dual warm start (NlpSolver::solve); empty: a
  // cold start from `inputs`. LtpPlanner gives them to its warm start alone
  // (start 0, the previous plan shifted); the alternatives start cold.
  Multipliers duals;
};

// A steered guess: from `state`, turn by `heading_change` (rad) at up to the
// yaw-rate bound, and pitch to `pitch` (rad) for `pitch_steps` steps, then
// level, each step's input found by simulating the model.
InputMatrix steered_inputs(const State& state, const Constraints& constraints, const Horizon& horizon,
                           double heading_change, double pitch, int pitch_steps);

// Smooth random inputs: yaw and pitch rates from a random walk of random
// knots, within the bounds (deterministic for a seed).
InputMatrix random_smooth_inputs(const Constraints& constraints, const Horizon& horizon, std::uint64_t seed);

// The first `count` guesses of the list above (`first` replaces the default
// as start 0 when given, e.g. a warm start or the file's initial_inputs).
std::vector<InitialGuess> initial_guesses(const State& state, const Constraints& constraints,
                                          const Horizon& horizon, int count,
                                          const InputMatrix* first = nullptr);

// Guesses ranked by how promising they look before any solve: `first` (or
// the spec's default guess) as start 0, right90 and left90 (as above) as
// starts 1 and 2, then the best `count - 3` of a pool of 27: the steered
// guesses for every heading change in 45 deg steps (ahead, right and left
// 45/90/135/180), each level, diving and climbing as above, but the two
// level 90s already taken, and the two S-turns; ordered by the score
//   objective(rollout) + 1000 * violation(rollout)
// measured on the guess itself (inputs clamped, rolled out; the violation in
// each constraint's unit, as Constraints::max_violation); ties keep pool
// order; past 30 guesses, random_smooth_inputs. Costs 27 rollouts and
// evaluations of the objective (for the LTP, GP values at 20 points each),
// no solve. The weight 1000 puts rollouts that (nearly) satisfy the
// constraints first: on per-start data from planning_guess_pool (89
// generated problems, seeds 1 and 2) every weight from 100 to 10^4 did
// as well or better than 10 or less (README, "Against local optima").
std::vector<InitialGuess> ranked_guesses(const ShootingProblem& problem, int count, const InputMatrix* first = nullptr);

struct StartReport {
  std::string name;
  Solution solution;
};

struct MultistartResult {
  Solution best;                   // the winner, or the least bad start when none is feasible
  int winner = -1;                 // index into starts of a feasible winner; -1: none feasible
  std::vector<StartReport> starts;
  int total_iterations = 0;
  double total_time_s = 0.0;
};

// Solves from every guess in order.
MultistartResult solve_multistart(NlpSolver& solver, const ShootingProblem& problem,
                                  const std::vector<InitialGuess>& guesses, double feasibility_tol = 1e-6);

// The same on several solvers at once: guess i is solved by solvers[i % size]
// in its own thread. Every start's result is that of a sequential solve, and
// the winner is chosen in guess order, so the outcome does not depend on the
// number of threads. total_time_s is the longest thread's sum (the wall time).
MultistartResult solve_multistart(const std::vector<NlpSolver*>& solvers, const ShootingProblem& problem,
                                  const std::vector<InitialGuess>& guesses, double feasibility_tol = 1e-6);

// The winner among solved starts (in guess order): the feasible one with the
// lowest objective, else the least violating one as `best` with winner = -1.
MultistartResult combine_starts(std::vector<StartReport> starts, double feasibility_tol);

// `floe plan --multistart M`: the M ranked_guesses (start 0 the spec's
// single-start guess, or the file's initial_inputs),
// on one thread per solver; `best` carries the iterations summed over the
// starts and the wall time (the busiest thread's sum of solve times; with one
// solver, the sum).
MultistartResult solve_multistart(const std::vector<NlpSolver*>& solvers, const LtpProblem& problem, int count);
MultistartResult solve_multistart(NlpSolver& solver, const LtpProblem& problem, int count);

}  // namespace floe::planning
