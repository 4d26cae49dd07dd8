// floe plan: solve a planning-problem file (shared/spec/planning-problem.md)
// with the same library code the planner processes use, and print the answer.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/core/busy_load.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/problem_file.hpp"
#include "floe/planning/solver.hpp"

namespace {

const char* const kSynopsis =
    "floe plan PROBLEM.json [--repeat K] [--multistart M [--threads T]] [--gp-threads G] [--hessian exact|lbfgs] "
    "[--linear-solver frontal|mumps] [--ipopt key=value ...] [--no-certify] [--load N] [--verbose]";

const char* const kHelp =
    "\n"
    "Solves one LTP or STP problem file and writes the answer JSON to stdout:\n"
    "  {status, objective, iterations, solve_time_s, inputs, states, max_constraint_violation}\n"
    "states are the returned inputs re-simulated through the RK4 model; objective and\n"
    "max_constraint_violation are measured on them.\n"
    "\n"
    "  --repeat K        solve K times (K >= 1); solve_time_s is the median wall time of\n"
    "                    the solve alone (loading the file excluded)\n"
    "  --multistart M    LTP: solve from M initial guesses (the default guess, right90,\n"
    "                    left90, then the steered turns, dives, climbs and S-turns whose\n"
    "                    rollouts score best), keep the best feasible answer;\n"
    "                    iterations are summed over the starts; solve_time_s is the wall\n"
    "                    time of the multistart (the busiest thread's solves)\n"
    "  --threads T       multistart: solve the starts on T threads (default: the number of\n"
    "                    cores, at most M); the answer does not depend on T\n"
    "  --gp-threads G    threads sharing each GP evaluation of one LTP solve (1..64; default:\n"
    "                    the cores the starts leave idle, at most 4, e.g. 2 for a single\n"
    "                    start on 2 cores; used from 64 GP samples); the answer does not\n"
    "                    depend on G\n"
    "  --hessian MODE    exact (default) or lbfgs (Ipopt limited-memory quasi-Newton)\n"
    "  --linear-solver S frontal (default: floe's frontal LDL^T, registered as Ipopt's MA27)\n"
    "                    or mumps (Ipopt's MUMPS)\n"
    "  --ipopt key=value extra Ipopt option (repeatable), e.g. --ipopt mu_strategy=adaptive\n"
    "  --no-certify      STP: always run Ipopt from the default guess. Without it, an STP\n"
    "                    whose reference inputs are within bounds and roll out feasibly\n"
    "                    (violation <= 1e-6) is answered with the reference itself, which\n"
    "                    is then the optimum (objective 0, iterations 0), as floe-stp does\n"
    "  --load N          benchmark beside N busy processes (0..64, default 0): floe plan starts\n"
    "                    N child processes that spin on a core each while it solves, and\n"
    "                    kills them before it prints (planning_load_bench compares thread\n"
    "                    counts under load in one run)\n"
    "  --verbose         per-start results of a multistart on stderr\n"
    "\n"
    "Defaults: Ipopt tol 1e-6, max_iter 500, mu_strategy monotone. Exit 0 with an answer (any status,\n"
    "infeasible included); 2 on a malformed file or bad arguments, naming the field.\n";

double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

int run_plan(const std::vector<std::string>& argv) {
  using namespace floe::planning;
  floe::core::Args args(argv, kSynopsis);
  if (args.help_requested()) {
    std::cout << "usage: " << kSynopsis << "\n" << kHelp;
    return 0;
  }
  const int repeat = args.integer("--repeat", 1);
  const int multistart = args.integer("--multistart", 1);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = args.integer("--threads", std::min(cores, multistart));
  // The cores the starts leave idle share each solve's GP evaluations, at
  // most 4 by default: a call has ~20 points, and every helper spins ~50 us
  // after each call before it sleeps.
  const int idle_cores = cores / std::max(1, std::min(threads, multistart));
  const int gp_threads = args.integer("--gp-threads", std::clamp(idle_cores, 1, 4));
  const auto hessian = args.option("--hessian");
  const auto ipopt_options = args.options("--ipopt");
  const auto linear_solver = args.option("--linear-solver");
  const bool verbose = args.flag("--verbose");
  const bool certify = !args.flag("--no-certify");
  const int load = args.integer("--load", 0);
  const auto files = args.positionals(1, 1);
  if (repeat < 1) throw floe::core::UsageError("--repeat: expected an integer >= 1, got " + std::to_string(repeat));
  if (multistart < 1)
    throw floe::core::UsageError("--multistart: expected an integer >= 1, got " + std::to_string(multistart));
  if (threads < 1) throw floe::core::UsageError("--threads: expected an integer >= 1, got " + std::to_string(threads));
  if (load < 0 || load > 64)
    throw floe::core::UsageError("--load: expected an integer in 0..64, got " + std::to_string(load));
  if (gp_threads < 1 || gp_threads > 64)
    throw floe::core::UsageError("--gp-threads: expected an integer in 1..64, got " + std::to_string(gp_threads));

  SolverOptions options;
  if (hessian) {
    if (*hessian == "exact")
      options.hessian = HessianMode::Exact;
    else if (*hessian == "lbfgs")
      options.hessian = HessianMode::LimitedMemory;
    else
      throw floe::core::UsageError("--hessian: expected exact or lbfgs, got '" + *hessian + "'");
  }
  if (linear_solver) {
    if (*linear_solver != "frontal" && *linear_solver != "mumps")
      throw floe::core::UsageError("--linear-solver: expected frontal or mumps, got '" + *linear_solver + "'");
    options.linear_solver = *linear_solver;
  }
  for (const auto& o : ipopt_options) options.ipopt.push_back(parse_ipopt_option(o));
  options.clock = wall_seconds;
  options.gp_threads = gp_threads;

  const ProblemFile file = load_problem_file(files[0]);
  if (multistart > 1 && file.kind != ProblemKind::Ltp)
    throw floe::core::UsageError("--multistart: only LTP problems have a multistart, got kind stp");

  NlpSolver solver(options);
  std::vector<std::unique_ptr<NlpSolver>> extra;  // multistart threads beyond the first
  std::vector<NlpSolver*> solvers{&solver};
  for (int t = 1; t < std::min(threads, multistart); ++t) {
    extra.push_back(std::make_unique<NlpSolver>(options));
    solvers.push_back(extra.back().get());
  }
  std::vector<double> times;
  Solution answer;
  std::optional<floe::core::BusyLoad> busy;
  if (load > 0) busy.emplace(load);
  for (int i = 0; i < repeat; ++i) {
    if (file.kind == ProblemKind::Stp) {
      const double t0 = wall_seconds();
      std::optional<Solution> certified;
      if (certify) certified = certified_reference(make_shooting_problem(*file.stp));
      if (certified) {
        answer = std::move(*certified);
        answer.solve_time_s = wall_seconds() - t0;
      } else {
        answer = solver.solve(*file.stp);
      }
    } else if (multistart == 1) {
      answer = solver.solve(*file.ltp);
    } else {
      const MultistartResult result = solve_multistart(solvers, *file.ltp, multistart);
      answer = result.best;
      if (verbose && i == 0) {
        for (std::size_t s = 0; s < result.starts.size(); ++s)
          std::cerr << "floe plan: start " << s << " (" << result.starts[s].name << "): "
                    << to_string(result.starts[s].solution.status) << " objective "
                    << result.starts[s].solution.objective << " iterations " << result.starts[s].solution.iterations
                    << (static_cast<int>(s) == result.winner ? "  <- best" : "") << "\n";
      }
    }
    times.push_back(answer.solve_time_s);
  }
  busy.reset();
  std::sort(times.begin(), times.end());
  answer.solve_time_s = 0.5 * (times[(times.size() - 1) / 2] + times[times.size() / 2]);  // median
  std::cout << answer_json(answer) << "\n";
  return 0;
}

}  // namespace

FLOE_COMMAND("plan", "solve an LTP/STP planning-problem file with Ipopt, print the answer JSON", run_plan);
