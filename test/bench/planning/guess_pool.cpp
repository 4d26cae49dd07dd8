// Data for choosing the multistart's guesses: for each generated LTP problem,
// solves a wide pool of steered guesses (every heading change in 45 deg steps
// x level / dive / climb, the S-turns, the default) and R seeded random smooth
// guesses, and prints one CSV row per start:
//   n,seed,name,kind,rollout_objective,rollout_violation,objective,feasible,iterations
// rollout_* are measured on the guess itself (inputs clamped, rolled out), before
// any solve: a cheap score a selection rule can use.
//
//   planning_guess_pool [--sizes 0,50,100,200,400,800] [--problems 8] [--random 30] [--seed 1]
// and test/bench/planning/guess_pool_analysis.py scores selection rules on the CSV.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "floe/core/angles.hpp"
#include "floe/core/args.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/multistart.hpp"

namespace fp = floe::planning;

int main(int argc, char** argv) {
  try {
    floe::core::Args args(std::vector<std::string>(argv + 1, argv + argc),
                          "planning_guess_pool [--sizes 0,50,...] [--problems K] [--random R] [--seed S]");
    const std::string sizes_text = args.option("--sizes").value_or("0,50,100,200,400,800");
    const int problems = args.integer("--problems", 8);
    const int random = args.integer("--random", 30);
    const int seed = args.integer("--seed", 1);
    args.positionals(0, 0);
    std::vector<int> sizes;
    std::stringstream ss(sizes_text);
    for (std::string item; std::getline(ss, item, ',');) sizes.push_back(std::stoi(item));
    const double pi = floe::core::kPi;

    fp::NlpSolver solver;
    std::printf("n,seed,name,kind,rollout_objective,rollout_violation,objective,feasible,iterations\n");
    for (const int n : sizes)
      for (int i = 0; i < problems; ++i) {
        const std::uint64_t s = static_cast<std::uint64_t>(seed) * 100000 + static_cast<std::uint64_t>(n) * 100 + i;
        const fp::GeneratedLtp g = fp::generate_ltp(n, s);
        const fp::ShootingProblem sp = fp::make_shooting_problem(g.problem);
        const fp::Constraints& c = g.problem.constraints;
        std::vector<fp::InitialGuess> pool = fp::initial_guesses(g.problem.state, c, g.problem.horizon, 16);
        const double down = 0.75 * c.bounds.theta.lo, up = 0.75 * c.bounds.theta.hi;
        const int half = g.problem.horizon.steps / 2;
        for (int h = -4; h <= 4; ++h)
          for (int p = 0; p < 3; ++p) {
            const double pitch = p == 0 ? 0.0 : (p == 1 ? down : up);
            pool.push_back({"h" + std::to_string(45 * h) + (p == 0 ? "" : (p == 1 ? "_dive" : "_climb")),
                            fp::steered_inputs(g.problem.state, c, g.problem.horizon, h * pi / 4, pitch, p ? half : 0)});
          }
        for (int r = 0; r < random; ++r)
          pool.push_back({"random" + std::to_string(r),
                          fp::random_smooth_inputs(c, g.problem.horizon, 0xabc000ULL + s * 97 + static_cast<std::uint64_t>(r))});
        for (const fp::InitialGuess& guess : pool) {
          fp::InputMatrix u;
          fp::StateMatrix x;
          fp::starting_point(sp, guess.inputs, u, x);
          const fp::Solution roll = fp::evaluate_inputs(sp, u, fp::SolveStatus::Solved);
          const fp::Solution sol = solver.solve(sp, guess.inputs);
          const bool is_random = guess.name.rfind("random", 0) == 0;
          std::printf("%d,%d,%s,%s,%.10g,%.6g,%.10g,%d,%d\n", n, i, guess.name.c_str(), is_random ? "random" : "pool",
                      roll.objective, roll.max_constraint_violation, sol.objective, fp::is_feasible(sol) ? 1 : 0,
                      sol.iterations);
          std::fflush(stdout);
        }
      }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planning_guess_pool: %s\n", e.what());
    return 2;
  }
}
