// Planner solve times beside competing busy processes (run by hand, never by ctest):
//   build/bin/planning_load_bench [--rounds R] [--loads 0,1,2] [--gp-threads 1,2] FILE.json ...
// Solves every problem file (shared/spec/planning-problem.md; an STP with
// Ipopt from the default guess, as `floe plan --no-certify`) with each GP
// thread count, beside 0, 1 and 2 busy child processes the program starts
// itself (floe::core::BusyLoad, killed after each load's turn). The
// configurations alternate within every round (the loads' order and the
// thread counts' order rotate from round to round), so that all of them see
// the same drift of a shared machine; the table gives each configuration's
// median wall time over the rounds and its ratio to one thread under the
// same load. The default --gp-threads list is 1 and floe plan's default for
// a single start (the cores, at most 4).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "floe/core/busy_load.hpp"
#include "floe/core/task_team.hpp"
#include "floe/planning/problem_file.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;

namespace {

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<int> int_list(const std::string& flag, const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(item, &used);
    } catch (...) {
      used = 0;
    }
    if (used != item.size() || v < 0 || v > 64) {
      std::cerr << "planning_load_bench: " << flag << ": expected comma-separated integers in 0..64, got '" << text
                << "'\n";
      std::exit(2);
    }
    out.push_back(v);
  }
  if (out.empty()) {
    std::cerr << "planning_load_bench: " << flag << ": empty list\n";
    std::exit(2);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

std::string stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.rfind(".json");
  return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

int main(int argc, char** argv) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int rounds = 7;
  std::vector<int> loads{0, 1, 2};
  std::vector<int> gp_threads{1, std::clamp(cores, 1, 4)};
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "planning_load_bench: " << a << ": missing value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--rounds") {
      rounds = int_list(a, value()).at(0);
      if (rounds < 1) {
        std::cerr << "planning_load_bench: --rounds: expected an integer >= 1\n";
        return 2;
      }
    } else if (a == "--loads") {
      loads = int_list(a, value());
    } else if (a == "--gp-threads") {
      gp_threads = int_list(a, value());
      for (const int g : gp_threads)
        if (g < 1) {
          std::cerr << "planning_load_bench: --gp-threads: expected integers >= 1\n";
          return 2;
        }
    } else if (a == "--help" || a == "-h") {
      std::cout << "usage: planning_load_bench [--rounds R] [--loads 0,1,2] [--gp-threads 1," << gp_threads[1]
                << "] FILE.json ...\n";
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "planning_load_bench: unknown option " << a << "\n";
      return 2;
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    std::cerr << "usage: planning_load_bench [--rounds R] [--loads 0,1,2] [--gp-threads 1,2] FILE.json ...\n";
    return 2;
  }
  std::vector<fp::ProblemFile> files;
  for (const auto& p : paths) files.push_back(fp::load_problem_file(p));  // InputError names the file and field

  std::map<int, std::unique_ptr<fp::NlpSolver>> solvers;
  for (const int g : gp_threads) {
    fp::SolverOptions o;
    o.gp_threads = g;
    o.clock = wall_seconds;
    solvers[g] = std::make_unique<fp::NlpSolver>(o);
  }
  std::map<std::size_t, std::map<int, std::map<int, std::vector<double>>>> times;  // [file][load][g]
  std::map<std::size_t, fp::Solution> first;  // each file's first answer: every other must be the same bits
  bool same_answers = true;
  std::fprintf(stderr, "planning_load_bench: %d rounds x %zu loads x %zu files x %zu thread counts on %d cores\n",
               rounds, loads.size(), files.size(), gp_threads.size(), cores);
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t li = 0; li < loads.size(); ++li) {
      const int load = loads[(li + static_cast<std::size_t>(r)) % loads.size()];
      const floe::core::BusyLoad busy(load);
      for (std::size_t f = 0; f < files.size(); ++f) {
        for (std::size_t gi = 0; gi < gp_threads.size(); ++gi) {
          const int g = gp_threads[(gi + static_cast<std::size_t>(r)) % gp_threads.size()];
          fp::NlpSolver& solver = *solvers[g];
          const fp::Solution s = files[f].ltp ? solver.solve(*files[f].ltp) : solver.solve(*files[f].stp);
          times[f][load][g].push_back(s.solve_time_s);
          const auto [it, added] = first.emplace(f, s);
          if (!added && (it->second.iterations != s.iterations || it->second.objective != s.objective ||
                         it->second.inputs != s.inputs))
            same_answers = false;
        }
      }
    }
    std::fprintf(stderr, "planning_load_bench: round %d/%d done\n", r + 1, rounds);
  }

  std::printf("median solve wall time over %d rounds (ms), ratio to --gp-threads %d under the same load\n", rounds,
              gp_threads[0]);
  std::printf("%-16s %5s %5s", "file", "iter", "load");
  for (const int g : gp_threads) std::printf("  %10s", ("gp " + std::to_string(g)).c_str());
  for (std::size_t gi = 1; gi < gp_threads.size(); ++gi)
    std::printf("  %9s", ("ratio " + std::to_string(gp_threads[gi])).c_str());
  std::printf("\n");
  for (std::size_t f = 0; f < files.size(); ++f)
    for (const int load : loads) {
      std::printf("%-16s %5d %5d", stem(paths[f]).c_str(), first[f].iterations, load);
      for (const int g : gp_threads) std::printf("  %10.2f", 1e3 * median(times[f][load][g]));
      const double base = median(times[f][load][gp_threads[0]]);
      for (std::size_t gi = 1; gi < gp_threads.size(); ++gi)
        std::printf("  %9.3f", median(times[f][load][gp_threads[gi]]) / base);
      std::printf("\n");
    }
  const floe::core::TaskTeam& team = floe::core::TaskTeam::for_this_thread(0);
  std::printf("GP parts finished first by helpers: %llu; run again by the caller rather than waited for: %llu\n",
              static_cast<unsigned long long>(team.parts_won_by_helpers()),
              static_cast<unsigned long long>(team.parts_overtaken()));
  std::printf("answers identical for every thread count and load: %s\n", same_answers ? "yes" : "NO");
  return same_answers ? 0 : 1;
}
