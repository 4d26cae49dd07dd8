// Planner solve times (Google Benchmark; run by hand, never by ctest):
//   build-x/test/bench/planning/planning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// STP and LTP single-start solves on generated problems (n = 0, 200, 400,
// 800 GP samples) and on the shared reference instances, plus the LTP
// multistart with 8 guesses.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>

#include "floe/planning/generator.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/problem_file.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;

namespace {

const fp::LtpProblem& generated_ltp(int n) {
  static std::map<int, fp::GeneratedLtp> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, fp::generate_ltp(n, 1000 + static_cast<std::uint64_t>(n))).first;
  return it->second.problem;
}

void report(benchmark::State& state, const fp::Solution& s) {
  state.counters["iterations"] = s.iterations;
  state.counters["objective"] = s.objective;
  state.SetLabel(fp::to_string(s.status));
}

void BM_StpGenerated(benchmark::State& state) {
  const fp::GeneratedStp g = fp::generate_stp(0, 7);
  fp::NlpSolver solver;
  fp::Solution s;
  for (auto _ : state) s = solver.solve(g.problem);
  report(state, s);
}
BENCHMARK(BM_StpGenerated)->Unit(benchmark::kMillisecond);

// gp_threads 2: the second core shares each GP evaluation (wall time).
void BM_LtpGenerated(benchmark::State& state) {
  const fp::LtpProblem& p = generated_ltp(static_cast<int>(state.range(0)));
  fp::SolverOptions o;
  o.hessian = state.range(1) ? fp::HessianMode::LimitedMemory : fp::HessianMode::Exact;
  o.gp_threads = static_cast<int>(state.range(2));
  fp::NlpSolver solver(o);
  fp::Solution s;
  for (auto _ : state) s = solver.solve(p);
  report(state, s);
}
BENCHMARK(BM_LtpGenerated)
    ->ArgsProduct({{0, 200, 400, 800}, {0}, {1, 2}})
    ->ArgNames({"n", "lbfgs", "gp_threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LtpGenerated)
    ->ArgsProduct({{0, 200}, {1}, {1}})
    ->ArgNames({"n", "lbfgs", "gp_threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// M = 8 ranked guesses on `threads` threads (wall time: UseRealTime).
void BM_LtpMultistart8(benchmark::State& state) {
  const fp::LtpProblem& p = generated_ltp(static_cast<int>(state.range(0)));
  std::vector<std::unique_ptr<fp::NlpSolver>> owned;
  std::vector<fp::NlpSolver*> solvers;
  for (int t = 0; t < state.range(1); ++t) {
    owned.push_back(std::make_unique<fp::NlpSolver>());
    solvers.push_back(owned.back().get());
  }
  fp::MultistartResult r;
  for (auto _ : state) r = fp::solve_multistart(solvers, p, 8);
  report(state, r.best);
}
BENCHMARK(BM_LtpMultistart8)
    ->ArgsProduct({{0, 200, 800}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_SharedInstance(benchmark::State& state, const std::string& name) {
  const std::string path = std::string(FLOE_SHARED_DIR) + "/reference/planning/instances/" + name + ".json";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError((path + " is absent").c_str());
    return;
  }
  const fp::ProblemFile f = fp::load_problem_file(path);
  fp::NlpSolver solver;
  fp::Solution s;
  for (auto _ : state) s = f.ltp ? solver.solve(*f.ltp) : solver.solve(*f.stp);
  report(state, s);
}
BENCHMARK_CAPTURE(BM_SharedInstance, stp_s01, std::string("stp_s01"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SharedInstance, stp_s02, std::string("stp_s02"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SharedInstance, ltp_n0000_s1, std::string("ltp_n0000_s1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SharedInstance, ltp_n0100_s1, std::string("ltp_n0100_s1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SharedInstance, ltp_n0400_s2, std::string("ltp_n0400_s2"))->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
