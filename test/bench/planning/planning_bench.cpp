// Planner solve times (Google Benchmark; run by hand, never by ctest):
//   build/bin/planning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true [--load=K]
// STP and LTP single-start solves on generated problems (n = 0, 200, 400,
// 800 GP samples) and on the shared reference instances, the LTP multistart
// with 8 guesses, and one GP reward evaluation (20 points, as in one LTP
// call) on 1 and 2 threads. --load=K runs everything beside K busy child
// processes (floe::core::BusyLoad); planning_load_bench compares the thread
// counts under load in one alternating run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <random>

#include "floe/core/busy_load.hpp"
#include "floe/core/task_team.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/ltp_objective.hpp"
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

// One GP reward evaluation of `points` positions at `order` (0: values, as in
// the line search; 2: with Hessians) on `threads` threads; wall time.
// "helper_share": the fraction of the parts the helpers finished first;
// "overtaken": of the parts the caller ran again rather than wait for a helper.
void BM_GpReward(benchmark::State& state) {
  const fp::LtpProblem& p = generated_ltp(static_cast<int>(state.range(0)));
  const int order = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  const int points = 20;
  const fp::GpRewardCost cost(p.gp, p.weights.variance, p.weights.mean, threads);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix3Xd pos(3, points);
  for (int k = 0; k < points; ++k) pos.col(k) << 300 * u(rng), 300 * u(rng), 5 + 40 * u(rng);
  Eigen::VectorXd values;
  Eigen::Matrix3Xd gradients;
  std::vector<Eigen::Matrix3d> hessians;
  floe::core::TaskTeam& team = floe::core::TaskTeam::for_this_thread(std::max(0, threads - 1));
  const std::uint64_t before = team.parts_won_by_helpers(), overtaken = team.parts_overtaken();
  for (auto _ : state) {
    // A new point each call (as Ipopt's trial points): no prediction reuse.
    pos(0, 0) += 1e-3;
    cost.evaluate(pos, order, values, gradients, hessians);
    benchmark::DoNotOptimize(values.data());
  }
  const double parts = static_cast<double>(state.iterations()) * cost.parts_for(p.gp.size(), points, order);
  state.counters["helper_share"] = static_cast<double>(team.parts_won_by_helpers() - before) / parts;
  state.counters["overtaken"] = static_cast<double>(team.parts_overtaken() - overtaken) / parts;
}
BENCHMARK(BM_GpReward)
    ->ArgsProduct({{32, 64, 100, 200, 400, 800}, {0, 2}, {1, 2}})
    ->ArgNames({"n", "order", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// The price of a split on one thread: 20 points predicted in parts of
// `size` points (CPU time of the caller; GpRewardCost::part_points).
void BM_GpRewardParts(benchmark::State& state) {
  const floe::gp::GaussianProcess& gp = generated_ltp(static_cast<int>(state.range(0))).gp;
  const auto level = state.range(1) ? floe::gp::Derivatives::Hessian : floe::gp::Derivatives::None;
  const int size = static_cast<int>(state.range(2));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> xyz(60);
  for (int k = 0; k < 20; ++k) {
    xyz[static_cast<std::size_t>(3 * k)] = 300 * u(rng);
    xyz[static_cast<std::size_t>(3 * k + 1)] = 300 * u(rng);
    xyz[static_cast<std::size_t>(3 * k + 2)] = 5 + 40 * u(rng);
  }
  std::vector<floe::gp::PointPrediction> out(20);
  for (auto _ : state) {
    xyz[0] += 1e-3;
    for (int b = 0; b < 20; b += size)
      gp.predict_points(xyz.data() + 3 * b, static_cast<std::size_t>(std::min(size, 20 - b)), level, out.data() + b);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_GpRewardParts)
    ->ArgsProduct({{100, 400, 800}, {0, 1}, {20, 16, 8}})
    ->ArgNames({"n", "hessian", "size"})
    ->Unit(benchmark::kMicrosecond);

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

// --load=K (before Google Benchmark's own flags): K busy processes beside
// every benchmark, started before the first and killed after the last.
int main(int argc, char** argv) {
  int load = 0;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strncmp(argv[i], "--load=", 7) == 0) {
      char* end = nullptr;
      const long k = std::strtol(argv[i] + 7, &end, 10);
      if (*end != '\0' || k < 0 || k > 64) {
        std::cerr << "planning_bench: --load: expected an integer in 0..64, got '" << (argv[i] + 7) << "'\n";
        return 2;
      }
      load = static_cast<int>(k);
    } else {
      rest.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(count, rest.data())) return 2;
  floe::core::BusyLoad busy(load);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
