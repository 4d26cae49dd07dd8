#include "floe/planning/multistart.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <random>
#include <thread>

#include "floe/core/angles.hpp"

namespace floe::planning {

namespace {

constexpr double kPi = floe::core::kPi;
// ranked_guesses' score: objective + kViolationWeight * violation (m, rad, ...).
constexpr double kViolationWeight = 1000.0;

double uniform01(std::mt19937_64& rng) {
  // 53 random bits -> [0, 1); std::uniform_real_distribution is implementation-defined.
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// S-turn: yaw rate sign * r_max/2 sin(2 pi k / N), level.
InputMatrix s_turn(const Constraints& constraints, int steps, double sign) {
  const Bounds& b = constraints.bounds;
  const double rmax = std::min(std::abs(b.r.lo), std::abs(b.r.hi));
  InputMatrix inputs(3, steps);
  for (int k = 0; k < steps; ++k)
    inputs.col(k) = constraints.clamp_input(Input(b.u.lo, 0.0, sign * 0.5 * rmax * std::sin(2.0 * kPi * k / steps)));
  return inputs;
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
  add("s_right", s_turn(constraints, horizon.steps, 1.0));
  add("s_left", s_turn(constraints, horizon.steps, -1.0));
  add("right135", steer(3 * kPi / 4, 0.0, 0));
  add("left135", steer(-3 * kPi / 4, 0.0, 0));
  for (std::uint64_t i = 0; static_cast<int>(guesses.size()) < count; ++i)
    add("random" + std::to_string(i), random_smooth_inputs(constraints, horizon, 0x5eed0000ULL + i));
  return guesses;
}

std::vector<InitialGuess> ranked_guesses(const ShootingProblem& problem, int count, const InputMatrix* first) {
  std::vector<InitialGuess> guesses;
  if (count <= 0) return guesses;
  const Constraints& c = problem.constraints;
  const Horizon horizon{problem.steps, problem.dt};
  guesses.push_back(first ? InitialGuess{"given", *first}
                          : InitialGuess{"default", default_initial_inputs(c, problem.steps)});

  // Start 0, then the two level 90 degree turns whatever their score, then the pool by score.
  const auto steer = [&](int turn45, double pitch, int steps) {  // heading change turn45 x 45 deg
    return steered_inputs(problem.initial_state, c, horizon, turn45 * kPi / 4, pitch, steps);
  };
  for (const auto& [name, turn45] : {std::pair<const char*, int>{"right90", 2}, {"left90", -2}})
    if (static_cast<int>(guesses.size()) < count) guesses.push_back({name, steer(turn45, 0.0, 0)});

  std::vector<InitialGuess> pool;
  const double down = 0.75 * c.bounds.theta.lo, up = 0.75 * c.bounds.theta.hi;
  const int half = problem.steps / 2;
  for (int h = -4; h <= 4; ++h) {
    const std::string heading = h == 0 ? "ahead" : (h > 0 ? "right" : "left") + std::to_string(45 * std::abs(h));
    for (int p = 0; p < 3; ++p) {
      if (p == 0 && std::abs(h) == 2) continue;  // right90, left90: taken above
      const double pitch = p == 0 ? 0.0 : (p == 1 ? down : up);
      pool.push_back({heading + (p == 0 ? "" : (p == 1 ? "_dive" : "_climb")), steer(h, pitch, p == 0 ? 0 : half)});
    }
  }
  pool.push_back({"s_right", s_turn(c, problem.steps, 1.0)});
  pool.push_back({"s_left", s_turn(c, problem.steps, -1.0)});

  // Scores of all rollouts, the position costs of all their states in one
  // batch (for the LTP one GP prediction call over 27 N points).
  const int n = problem.steps;
  const std::size_t count_pool = pool.size();
  StateMatrix all_states(5, static_cast<Eigen::Index>(count_pool) * n);
  std::vector<double> partial(count_pool);
  for (std::size_t i = 0; i < count_pool; ++i) {
    const InputMatrix inputs = c.clamp_inputs(pool[i].inputs);
    const StateMatrix states = rollout(problem.initial_state, inputs, problem.dt);
    all_states.middleCols(static_cast<Eigen::Index>(i) * n, n) = states;
    partial[i] = input_objective(problem, inputs) + kViolationWeight * c.max_violation(inputs, states);
  }
  Eigen::VectorXd values = Eigen::VectorXd::Zero(all_states.cols());
  if (problem.position_cost) {
    Eigen::Matrix3Xd gradients;
    std::vector<Eigen::Matrix3d> hessians;
    problem.position_cost->evaluate(all_states.topRows<3>(), 0, values, gradients, hessians);
  }
  std::vector<std::pair<double, std::size_t>> score;
  for (std::size_t i = 0; i < count_pool; ++i) {
    const double v = partial[i] + values.segment(static_cast<Eigen::Index>(i) * n, n).sum();
    score.push_back({std::isfinite(v) ? v : INFINITY, i});
  }
  std::stable_sort(score.begin(), score.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [value, i] : score) {
    if (static_cast<int>(guesses.size()) >= count) break;
    guesses.push_back(std::move(pool[i]));
  }
  for (std::uint64_t i = 0; static_cast<int>(guesses.size()) < count; ++i)
    guesses.push_back({"random" + std::to_string(i), random_smooth_inputs(c, horizon, 0x5eed0000ULL + i)});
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
  for (const InitialGuess& guess : guesses) starts.push_back({guess.name, solver.solve(problem, guess.inputs, guess.duals.empty() ? nullptr : &guess.duals)});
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
  // Each thread takes the next unsolved start: starts differ in cost (16 to
  // 300 iterations), and a start's answer does not depend on its thread.
  std::atomic<std::size_t> next{0};
  for (std::size_t t = 0; t < solvers.size(); ++t)
    threads.emplace_back([&, t] {
      try {
        for (std::size_t i = next++; i < guesses.size(); i = next++) {
          starts[i] = {guesses[i].name, solvers[t]->solve(problem, guesses[i].inputs,
                                                             guesses[i].duals.empty() ? nullptr : &guesses[i].duals)};
          busy[t] += starts[i].solution.solve_time_s;
        }
      } catch (...) {
        errors[t] = std::current_exception();
        next = guesses.size();  // the others stop after their current start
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
  // The solvers' gp_threads (the first's: they share one problem) split the GP evaluations.
  const ShootingProblem s = make_shooting_problem(problem, solvers.at(0)->options().gp_threads);
  const auto guesses = ranked_guesses(s, count, problem.initial_inputs ? &*problem.initial_inputs : nullptr);
  MultistartResult result = solve_multistart(solvers, s, guesses);
  result.best.iterations = result.total_iterations;
  result.best.solve_time_s = result.total_time_s;
  return result;
}

}  // namespace floe::planning
