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
#include "floe/core/json.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/plan_sequence.hpp"
#include "floe/planning/problem_file.hpp"
#include "floe/planning/solver.hpp"

namespace {

const char* const kSynopsis =
    "floe plan PROBLEM.json | --warm SEQUENCE.json [--modes off,primal,primal_dual] [--per-problem] [--repeat K] [--multistart M [--threads T]] [--gp-threads G] [--hessian exact|lbfgs] "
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
    "  --warm SEQ.json   a plan sequence (README.md, Plan sequence files; floe log export-plans writes\n"
    "                    one from a recorded mission): solve its problems in order the way the\n"
    "                    planner processes do, once per warm-start mode, and print per mode the\n"
    "                    Ipopt solves, their iterations (total, median, p95), solve times\n"
    "                    (median, p95), infeasible answers, and how far each answer is from\n"
    "                    the first mode's (objective, inputs). Modes (--modes, default all):\n"
    "                    off (cold: STP from the reference, LTP from the default guess),\n"
    "                    primal (from the previous answer shifted to t), primal_dual (the same\n"
    "                    with the previous solve's multipliers, Ipopt warm_start_init_point).\n"
    "                    The LTP is solved by its warm start alone (start 0; the alternatives\n"
    "                    start cold in every mode). --per-problem adds each problem's rows;\n"
    "                    --repeat K solves each sequence K times, times are the medians;\n"
    "                    --load, --gp-threads, --hessian, --linear-solver, --ipopt apply\n"
    "  --warm-mu-init X, --warm-bound-push X, --warm-mult-bound-push X\n"
    "                    the Ipopt settings of a primal-dual warm start (the solver block's\n"
    "                    warm_mu_init, warm_bound_push, warm_mult_bound_push; > 0)\n"
    "\n"
    "Defaults: Ipopt tol 1e-6, max_iter 500, mu_strategy monotone. Exit 0 with an answer (any status,\n"
    "infeasible included); 2 on a malformed file or bad arguments, naming the field.\n";

double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

double quantile_of(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// floe plan --warm: the sequence solved once per mode (see kHelp).
int run_warm(const floe::planning::SolverOptions& options, const std::string& path, const std::vector<std::string>& modes,
             int repeat, int load, bool per_problem) {
  using namespace floe::planning;
  const PlanSequence seq = load_plan_sequence(path);
  std::vector<WarmStart> chosen;
  for (const std::string& m : modes) {
    if (m == "off") chosen.push_back(WarmStart::Off);
    else if (m == "primal") chosen.push_back(WarmStart::Primal);
    else if (m == "primal_dual") chosen.push_back(WarmStart::PrimalDual);
    else throw floe::core::UsageError("--modes: expected a comma-separated list of off, primal, primal_dual, got '" + m + "'");
  }
  std::optional<floe::core::BusyLoad> busy;
  if (load > 0) busy.emplace(load);
  std::vector<std::vector<SequenceSolve>> results;
  std::vector<std::vector<std::vector<double>>> times;  // [mode][problem][repeat]
  for (const WarmStart mode : chosen) {
    std::vector<std::vector<double>> t(seq.entries.size());
    std::vector<SequenceSolve> first;
    for (int r = 0; r < repeat; ++r) {
      std::vector<SequenceSolve> solves = solve_plan_sequence(seq, options, mode);
      for (std::size_t i = 0; i < solves.size(); ++i) t[i].push_back(solves[i].solution.solve_time_s);
      if (r == 0) first = std::move(solves);
    }
    results.push_back(std::move(first));
    times.push_back(std::move(t));
  }
  busy.reset();
  floe::core::JsonWriter w;
  w.begin_object().field("kind", seq.kind == ProblemKind::Ltp ? "ltp" : "stp").field("problems", seq.entries.size());
  w.field("repeat", repeat).field("load", load);
  w.key("modes").begin_object();
  for (std::size_t m = 0; m < chosen.size(); ++m) {
    std::vector<double> iterations, solve_times;
    double total = 0.0, max_dobj = 0.0, max_dinput = 0.0;
    int infeasible = 0, warm_primal = 0, warm_dual = 0;
    for (std::size_t i = 0; i < seq.entries.size(); ++i) {
      const SequenceSolve& s = results[m][i];
      if (!is_feasible(s.solution)) ++infeasible;
      warm_primal += s.warm_primal ? 1 : 0;
      warm_dual += s.warm_dual ? 1 : 0;
      const Solution& ref = results[0][i].solution;
      if (is_feasible(s.solution) && is_feasible(ref)) {
        max_dobj = std::max(max_dobj, std::abs(s.solution.objective - ref.objective));
        max_dinput = std::max(max_dinput, (s.solution.inputs - ref.inputs).cwiseAbs().maxCoeff());
      }
      if (s.solution.iterations == 0) continue;  // no Ipopt solve (a certified STP reference)
      iterations.push_back(s.solution.iterations);
      solve_times.push_back(median_of(times[m][i]));
      total += s.solution.iterations;
    }
    w.key(to_string(chosen[m])).begin_object();
    w.field("ipopt_solves", iterations.size()).field("iterations_total", total);
    w.field("iterations_median", median_of(iterations)).field("iterations_p95", quantile_of(iterations, 0.95));
    w.field("solve_time_median_s", median_of(solve_times)).field("solve_time_p95_s", quantile_of(solve_times, 0.95));
    w.field("infeasible", infeasible).field("warm_primal", warm_primal).field("warm_dual", warm_dual);
    w.field("max_objective_difference", max_dobj).field("max_input_difference", max_dinput);
    w.end_object();
  }
  w.end_object();
  if (per_problem) {
    w.key("per_problem").begin_array();
    for (std::size_t i = 0; i < seq.entries.size(); ++i) {
      w.begin_object().field("t", seq.entries[i].t);
      for (std::size_t m = 0; m < chosen.size(); ++m) {
        const Solution& s = results[m][i].solution;
        w.key(to_string(chosen[m])).begin_object();
        w.field("status", to_string(s.status)).field("iterations", s.iterations);
        w.field("solve_time_s", median_of(times[m][i])).field("objective", s.objective);
        w.field("warm_dual", results[m][i].warm_dual);
        w.end_object();
      }
      w.end_object();
    }
    w.end_array();
  }
  w.end_object();
  std::cout << w.str() << "\n";
  return 0;
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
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
  const auto positive = [&](const char* name, double fallback) {
    const double v = args.number(name, fallback);
    if (!(v > 0.0)) throw floe::core::UsageError(std::string(name) + ": expected a number > 0, got " + std::to_string(v));
    return v;
  };
  floe::planning::WarmStartSettings warm;
  warm.mu_init = positive("--warm-mu-init", warm.mu_init);
  warm.bound_push = positive("--warm-bound-push", warm.bound_push);
  warm.mult_bound_push = positive("--warm-mult-bound-push", warm.mult_bound_push);
  const auto warm_file = args.option("--warm");
  const auto modes = args.option("--modes");
  const bool per_problem = args.flag("--per-problem");
  const auto files = args.positionals(warm_file ? 0 : 1, warm_file ? 0 : 1);
  if (!warm_file && (modes || per_problem))
    throw floe::core::UsageError(std::string(modes ? "--modes" : "--per-problem") + ": expected together with --warm SEQUENCE.json");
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
  options.warm = warm;

  if (warm_file)
    return run_warm(options, *warm_file, split_commas(modes.value_or("off,primal,primal_dual")), repeat, load, per_problem);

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
