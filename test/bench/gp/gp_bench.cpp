// GP benchmarks (Google Benchmark). Run, e.g.:
//   build-gp/bin/gp_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Models use the paper's hyperparameters and prior, samples uniform in the
// mission box [0,300]^2 x [0,30] m (seeded).
#include <benchmark/benchmark.h>

#include <random>

#include "floe/gp/fit.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace {

using namespace floe::gp;

struct Draw {
  std::mt19937_64 engine;
  explicit Draw(std::uint64_t seed) : engine(seed) {}
  double u() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  Eigen::Vector3d point() { return {300 * u(), 300 * u(), 30 * u()}; }
};

double field(const Eigen::Vector3d& p) {
  return std::exp(-std::pow((p[0] - 250) / 75, 2) - std::pow((p[1] - 150) / 75, 2) - std::pow((p[2] - 12) / 4, 2));
}

PriorMean paper_prior() {
  PriorMean p;
  p.kind = PriorMean::Kind::Gaussian;
  return p;
}

GaussianProcess model(std::size_t n, std::uint64_t seed = 1) {
  Draw d(seed);
  std::vector<Sample> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s[i].id = i;
    s[i].position = d.point();
    s[i].value = field(s[i].position) + 0.001 * (d.u() - 0.5);
  }
  return GaussianProcess::from_snapshot(Hyperparameters{}, paper_prior(), GpOptions{}, s);
}

// One rank-one append at size n (the sample is removed again, untimed).
void BM_AddSample(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  GaussianProcess gp = model(n);
  Draw d(99);
  std::uint64_t id = 1u << 30;
  gp.add(id, d.point(), 0.1);  // the factor's storage grows once (1.5x), untimed
  gp.remove(id++);
  for (auto _ : state) {
    const Eigen::Vector3d p = d.point();
    gp.add(id, p, field(p));
    state.PauseTiming();
    gp.remove(id++);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_AddSample)->Arg(200)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

// Full canonical refactorisation at size n (what an append avoids).
void BM_Refactor(benchmark::State& state) {
  GaussianProcess gp = model(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) gp.rebuild();
}
BENCHMARK(BM_Refactor)->Arg(200)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

// Removing the oldest sample (worst case: the whole factor is rotated).
void BM_RemoveOldest(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  GaussianProcess gp = model(n);
  Draw d(5);
  std::uint64_t id = 1u << 30;
  for (auto _ : state) {
    state.PauseTiming();
    const std::uint64_t oldest = gp.ids().front();
    state.ResumeTiming();
    gp.remove(oldest);
    state.PauseTiming();
    const Eigen::Vector3d p = d.point();
    gp.add(id++, p, field(p));
    state.ResumeTiming();
  }
}
BENCHMARK(BM_RemoveOldest)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

// The planner's call: 20 points, mean + variance (+ gradient, + Hessian).
void BM_Predict20(benchmark::State& state) {
  const GaussianProcess gp = model(static_cast<std::size_t>(state.range(0)));
  const auto deriv = static_cast<Derivatives>(state.range(1));
  Draw d(3);
  Eigen::Matrix3Xd pts(3, 20);
  for (int j = 0; j < 20; ++j) pts.col(j) = d.point();
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, deriv, out);  // grows the workspace
  for (auto _ : state) {
    pts(0, 0) += 1e-9;
    gp.predict_batch(pts, deriv, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Predict20)
    ->ArgsProduct({{200, 1000}, {static_cast<int>(Derivatives::None), static_cast<int>(Derivatives::Gradient),
                                 static_cast<int>(Derivatives::Hessian)}})
    ->ArgNames({"n", "deriv"})
    ->Unit(benchmark::kMicrosecond);

// The planner's pair of calls per accepted Ipopt point: mean + variance at
// the trial point, then the Hessian at the same 20 points (which reuses the
// first call's solve v = L^-1 k, see predict_batch).
void BM_Predict20NoneThenHessian(benchmark::State& state) {
  const GaussianProcess gp = model(static_cast<std::size_t>(state.range(0)));
  Draw d(3);
  Eigen::Matrix3Xd pts(3, 20);
  for (int j = 0; j < 20; ++j) pts.col(j) = d.point();
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, Derivatives::Hessian, out);  // grows the workspace
  for (auto _ : state) {
    pts(0, 0) += 1e-9;
    gp.predict_batch(pts, Derivatives::None, out);
    gp.predict_batch(pts, Derivatives::Hessian, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Predict20NoneThenHessian)->Arg(200)->Arg(1000)->ArgName("n")->Unit(benchmark::kMicrosecond);

// One evaluation of the log marginal likelihood with its gradient at n.
void BM_LogLikGradient(benchmark::State& state) {
  const GaussianProcess gp = model(static_cast<std::size_t>(state.range(0)));
  const Eigen::Matrix3Xd X = gp.positions();
  const Eigen::VectorXd y = gp.values();
  Eigen::Matrix<double, 5, 1> g;
  for (auto _ : state)
    benchmark::DoNotOptimize(log_marginal_likelihood(gp.hyperparameters(), gp.prior_mean(), NumericsOptions{}, X, y, &g));
}
BENCHMARK(BM_LogLikGradient)->Arg(500)->Unit(benchmark::kMillisecond);

// One fit at n = 500 (samples of the case-study field), `starts` starts.
void BM_Fit(benchmark::State& state) {
  const GaussianProcess gp = model(500);
  FitOptions opt;
  opt.starts = static_cast<int>(state.range(0));
  int evaluations = 0;
  for (auto _ : state) {
    const FitResult fit = fit_hyperparameters(gp, opt);
    evaluations = fit.iterations;
    benchmark::DoNotOptimize(fit.log_marginal_likelihood);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_Fit)->Arg(1)->Arg(4)->ArgName("starts")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
