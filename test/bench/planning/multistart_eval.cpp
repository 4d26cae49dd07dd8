// How often the multistart finds (within 1 %) the best objective known for
// a problem. For each generated LTP problem the "best known" is the best of
// a wide search: the default guess plus R seeded random smooth guesses
// (like the reference's 31 starts) and the M guesses under test.
//
//   planning_multistart_eval [--sizes 0,50,100,200,400,800] [--problems 5]
//                            [--random 30] [--guesses 8] [--seed 1] [--write DIR]
// prints one line per problem and a summary; --write DIR also writes each
// problem file (the spec's format) for `floe plan`.
#include <cmath>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "floe/core/args.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/problem_file.hpp"

namespace fp = floe::planning;

int main(int argc, char** argv) {
  try {
    floe::core::Args args(std::vector<std::string>(argv + 1, argv + argc),
                          "planning_multistart_eval [--sizes 0,50,...] [--problems K] [--random R] [--guesses M] [--seed S] [--write DIR]");
    const std::string sizes_text = args.option("--sizes").value_or("0,50,100,200,400,800");
    const int problems = args.integer("--problems", 5);
    const int random = args.integer("--random", 30);
    const int guesses = args.integer("--guesses", 8);
    const int seed = args.integer("--seed", 1);
    const auto write = args.option("--write");
    args.positionals(0, 0);
    std::vector<int> sizes;
    std::stringstream ss(sizes_text);
    for (std::string item; std::getline(ss, item, ',');) sizes.push_back(std::stoi(item));

    fp::NlpSolver solver;
    int total = 0, hits = 0, default_hits = 0;
    double time_m = 0.0;
    std::printf("%6s %5s %14s %14s %14s %8s %8s %-14s %9s\n", "n", "seed", "best_wide", "multistart", "default",
                "gap_M%", "gap_1%", "winner", "cpu_M_s");
    const auto now = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
    for (const int n : sizes)
      for (int i = 0; i < problems; ++i) {
        const std::uint64_t s = static_cast<std::uint64_t>(seed) * 100000 + static_cast<std::uint64_t>(n) * 100 + i;
        const fp::GeneratedLtp g = fp::generate_ltp(n, s);
        if (write) std::ofstream(*write + "/ltp_n" + std::to_string(n) + "_s" + std::to_string(s) + ".json") << fp::problem_json(g.problem, g.gp) << "\n";
        const fp::ShootingProblem sp = fp::make_shooting_problem(g.problem);
        const double t0 = now();
        const fp::MultistartResult m = fp::solve_multistart(solver, g.problem, guesses);
        const double t1 = now();
        // The wide search: the random guesses (the M guesses' results are reused).
        std::vector<fp::InitialGuess> wide;
        for (int r = 0; r < random; ++r)
          wide.push_back({"random" + std::to_string(r), fp::random_smooth_inputs(g.problem.constraints, g.problem.horizon, 0xabc000ULL + s * 97 + static_cast<std::uint64_t>(r))});
        const fp::MultistartResult w = fp::solve_multistart(solver, sp, wide);
        double best = m.winner >= 0 ? m.best.objective : INFINITY;
        if (w.winner >= 0) best = std::min(best, w.best.objective);
        const fp::Solution& d = m.starts[0].solution;
        const double gap_m = m.winner >= 0 ? (m.best.objective - best) / std::max(1e-9, std::abs(best)) : INFINITY;
        const double gap_d = fp::is_feasible(d) ? (d.objective - best) / std::max(1e-9, std::abs(best)) : INFINITY;
        ++total;
        hits += gap_m <= 0.01;
        default_hits += gap_d <= 0.01;
        time_m += t1 - t0;
        std::printf("%6d %5d %14.6g %14.6g %14.6g %8.3f %8.3f %-14s %9.3f\n", n, i, best, m.best.objective, d.objective,
                    100 * gap_m, 100 * gap_d, m.winner >= 0 ? m.starts[static_cast<std::size_t>(m.winner)].name.c_str() : "-",
                    t1 - t0);
        std::fflush(stdout);
      }
    std::printf("\nwithin 1%% of the wide best: multistart M=%d %d/%d (%.0f%%), default guess alone %d/%d (%.0f%%); "
                "multistart CPU %.1f s total\n",
                guesses, hits, total, 100.0 * hits / std::max(1, total), default_hits, total,
                100.0 * default_hits / std::max(1, total), time_m);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "planning_multistart_eval: " << e.what() << "\n";
    return 2;
  }
}
