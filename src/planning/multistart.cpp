#include "floe/planning/multistart.hpp"

#include <algorithm>
#include <exception>
#include <thread>

#include <algorithm>
#include <cmath>
#include <random>

#include "floe/core/angles.hpp"

namespace floe::planning {

namespace {

constexpr double kPi = floe::core::kPi;

double uniform01(std::mt19937_64& rng) {
  // 53 random bits -> [0, 1); std::uniform_real_distribution is implementation-defined.
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

InputMatrix steered_inputs(const State& state, const Constraints& constraints, const Horizon& horizon,
                           double heading_change, double pitch, int pitch_steps) {
  const Bounds& b = constraints.bounds;
  const double dt = horizon.dt;
  InputMatrix inputs(3, horizon.steps);
  State s = state;
  const double psi_target = state[4] + heading_change;
  for (int k = 0; k < horizon.steps; ++k) {
    const double theta_target = b.theta.clamp(k < pitch_steps ? pitch : 0.0);
    const double q = b.q.clamp((theta_target - s[3]) / dt);
    // psi' = r / cos(theta): the rate that closes the heading error in one step.
    const double r = b.r.clamp((psi_target - s[4]) * std::cos(s[3]) / dt);
    const Input nu(b.u.lo, q, r);
    inputs.col(k) = nu;
    s = rk4_step(s, nu, dt);
  }
  return inputs;
}

InputMatrix random_smooth_inputs(const Constraints& constraints, const Horizon& horizon, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Bounds& b = constraints.bounds;
  const int n = horizon.steps;
  // Knots every ~4 steps, linearly interpolated: smooth at the horizon's scale.
  const int spacing = 4;
  const int knots = n / spacing + 2;
  std::vector<double> qk(static_cast<std::size_t>(knots)), rk(static_cast<std::size_t>(knots));
  for (int i = 0; i < knots; ++i) {
    qk[static_cast<std::size_t>(i)] = b.q.lo + (b.q.hi - b.q.lo) * uniform01(rng);
    rk[static_cast<std::size_t>(i)] = b.r.lo + (b.r.hi - b.r.lo) * uniform01(rng);
  }
  InputMatrix inputs(3, n);
  for (int k = 0; k < n; ++k) {
    const int i = k / spacing;
    const double f = static_cast<double>(k % spacing) / spacing;
    const auto at = [&](const std::vector<double>& v) {
      return (1.0 - f) * v[static_cast<std::size_t>(i)] + f * v[static_cast<std::size_t>(i + 1)];
    };
    // Pitch rates are scaled down: held pitch rates saturate theta in ~2 s.
    inputs.col(k) = Input(b.u.lo, b.q.clamp(0.25 * at(qk)), b.r.clamp(at(rk)));
  }
  return inputs;
}

std::vector<InitialGuess> initial_guesses(const State& state, const Constraints& constraints, const Horizon& horizon,
                                          int count, const InputMatrix* first) {
  const Bounds& b = constraints.bounds;
  const int half = horizon.steps / 2;
  const double down = 0.75 * b.theta.lo, up = 0.75 * b.theta.hi;
  std::vector<InitialGuess> guesses;
  const auto add = [&](const std::string& name, InputMatrix inputs) {
    if (static_cast<int>(guesses.size()) < count) guesses.push_back({name, std::move(inputs)});
  };
  const auto steer = [&](double dpsi, double pitch, int steps) {
    return steered_inputs(state, constraints, horizon, dpsi, pitch, steps);
  };
  if (first != nullptr)
    add("given", *first);
  else
    add("default", default_initial_inputs(constraints, horizon.steps));
  // The first eight cover the headings (ahead, +-90, back) and the depths
  // (level, up, down) and two mixed turns; the rest refine.
  add("right90", steer(kPi / 2, 0.0, 0));
  add("left90", steer(-kPi / 2, 0.0, 0));
  add("dive", steer(0.0, down, half));
  add("climb", steer(0.0, up, half));
  add("right180", steer(kPi, 0.0, 0));
  add("left45_climb", steer(-kPi / 4, up, half));
  add("right45_dive", steer(kPi / 4, down, half));
  add("left180", steer(-kPi, 0.0, 0));
  add("left45_dive", steer(-kPi / 4, down, half));
  add("right45_climb", steer(kPi / 4, up, half));
  {
    InputMatrix s(3, horizon.steps), t(3, horizon.steps);
    const double rmax = std::min(std::abs(b.r.lo), std::abs(b.r.hi));
    for (int k = 0; k < horizon.steps; ++k) {
      const double r = 0.5 * rmax * std::sin(2.0 * kPi * k / horizon.steps);
      s.col(k) = constraints.clamp_input(Input(b.u.lo, 0.0, r));
      t.col(k) = constraints.clamp_input(Input(b.u.lo, 0.0, -r));
    }
    add("s_right", s);
    add("s_left", t);
  }
  add("right135", steer(3 * kPi / 4, 0.0, 0));
  add("left135", steer(-3 * kPi / 4, 0.0, 0));
  for (std::uint64_t i = 0; static_cast<int>(guesses.size()) < count; ++i)
    add("random" + std::to_string(i), random_smooth_inputs(constraints, horizon, 0x5eed0000ULL + i));
  return guesses;
}

MultistartResult combine_starts(std::vector<StartReport> starts, double feasibility_tol) {
  MultistartResult result;
  int least_bad = -1;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const Solution& s = starts[k].solution;
    result.total_iterations += s.iterations;
    result.total_time_s += s.solve_time_s;
    const int i = static_cast<int>(k);
    if (is_feasible(s, feasibility_tol)) {
      if (result.winner < 0 || s.objective < starts[static_cast<std::size_t>(result.winner)].solution.objective)
        result.winner = i;
    } else if (least_bad < 0 ||
               s.max_constraint_violation < starts[static_cast<std::size_t>(least_bad)].solution.max_constraint_violation) {
      least_bad = i;
    }
  }
  const int pick = result.winner >= 0 ? result.winner : least_bad;
  if (pick >= 0) result.best = starts[static_cast<std::size_t>(pick)].solution;
  result.starts = std::move(starts);
  return result;
}

MultistartResult solve_multistart(NlpSolver& solver, const ShootingProblem& problem,
                                  const std::vector<InitialGuess>& guesses, double feasibility_tol) {
  std::vector<StartReport> starts;
  for (const InitialGuess& guess : guesses) starts.push_back({guess.name, solver.solve(problem, guess.inputs)});
  return combine_starts(std::move(starts), feasibility_tol);
}

MultistartResult solve_multistart(const std::vector<NlpSolver*>& solvers, const ShootingProblem& problem,
                                  const std::vector<InitialGuess>& guesses, double feasibility_tol) {
  if (solvers.size() <= 1 || guesses.size() <= 1)
    return solve_multistart(*solvers.at(0), problem, guesses, feasibility_tol);
  std::vector<StartReport> starts(guesses.size());
  std::vector<double> busy(solvers.size(), 0.0);
  std::vector<std::exception_ptr> errors(solvers.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < solvers.size(); ++t)
    threads.emplace_back([&, t] {
      try {
        for (std::size_t i = t; i < guesses.size(); i += solvers.size()) {
          starts[i] = {guesses[i].name, solvers[t]->solve(problem, guesses[i].inputs)};
          busy[t] += starts[i].solution.solve_time_s;
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  for (auto& th : threads) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  MultistartResult result = combine_starts(std::move(starts), feasibility_tol);
  result.total_time_s = *std::max_element(busy.begin(), busy.end());
  return result;
}

MultistartResult solve_multistart(NlpSolver& solver, const LtpProblem& problem, int count) {
  return solve_multistart(std::vector<NlpSolver*>{&solver}, problem, count);
}

MultistartResult solve_multistart(const std::vector<NlpSolver*>& solvers, const LtpProblem& problem, int count) {
  const ShootingProblem s = make_shooting_problem(problem);
  const auto guesses = initial_guesses(problem.state, problem.constraints, problem.horizon, count,
                                       problem.initial_inputs ? &*problem.initial_inputs : nullptr);
  MultistartResult result = solve_multistart(solvers, s, guesses);
  result.best.iterations = result.total_iterations;
  result.best.solve_time_s = result.total_time_s;
  return result;
}

}  // namespace floe::planning
