// FrontalLdlt factor and solve on banded KKT-like chains like the planners'
// (Google Benchmark; run by hand, never by ctest):
//   build/bin/frontal_ldlt_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Per stage 4 "variables" (indefinite Hessian block) and 2 "constraints"
// (zero diagonal) coupled to the next stage: n = 6 x stages, fronts ~10.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "floe/ipopt_support/frontal_ldlt.hpp"

namespace fis = floe::ipopt_support;

namespace {

struct Chain {
  int n = 0;
  std::vector<int> r, c, order;
  std::vector<double> v;
  long la = 0, liw = 0;
};

Chain chain(int stages) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Chain t;
  t.n = 6 * stages;
  const auto add = [&](int i, int j, double x) { t.r.push_back(i), t.c.push_back(j), t.v.push_back(x); };
  for (int s = 0; s < stages; ++s) {
    const int v0 = 6 * s, c0 = 6 * s + 4;
    for (int a = 0; a < 4; ++a) {
      add(v0 + a, v0 + a, 2.0 * U(rng));
      for (int b = 0; b < a; ++b) add(v0 + a, v0 + b, 0.3 * U(rng));
    }
    for (int k = 0; k < 2; ++k) {
      add(c0 + k, c0 + k, 0.0);
      for (int a = 0; a < 4; ++a) add(c0 + k, v0 + a, U(rng));
      if (s + 1 < stages)
        for (int a = 0; a < 2; ++a) add(c0 + k, 6 * (s + 1) + a, U(rng));
    }
  }
  t.order.resize(static_cast<std::size_t>(t.n));
  fis::FrontalLdlt::analyse(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.order.data(), t.la, t.liw);
  t.la *= 5, t.liw *= 5;  // as Ipopt sizes MA27's arrays
  return t;
}

void BM_FrontalFactor(benchmark::State& state) {
  const Chain t = chain(static_cast<int>(state.range(0)));
  std::vector<double> a(static_cast<std::size_t>(t.la));
  std::vector<int> iw(static_cast<std::size_t>(t.liw));
  int negative = 0;
  long required = 0;
  for (auto _ : state) {
    const auto s = fis::FrontalLdlt::factor(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.v.data(),
                                           t.order.data(), 1e-8, a.data(), t.la, iw.data(), t.liw, negative, required);
    benchmark::DoNotOptimize(s);
  }
  state.counters["n"] = t.n;
  state.counters["negative"] = negative;
}
BENCHMARK(BM_FrontalFactor)->Arg(25)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);

void BM_FrontalSolve(benchmark::State& state) {
  const Chain t = chain(static_cast<int>(state.range(0)));
  std::vector<double> a(static_cast<std::size_t>(t.la));
  std::vector<int> iw(static_cast<std::size_t>(t.liw));
  int negative = 0;
  long required = 0;
  fis::FrontalLdlt::factor(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.v.data(), t.order.data(), 1e-8,
                          a.data(), t.la, iw.data(), t.liw, negative, required);
  std::vector<double> x(static_cast<std::size_t>(t.n), 1.0);
  for (auto _ : state) {
    fis::FrontalLdlt::solve(a.data(), iw.data(), x.data());
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["n"] = t.n;
}
BENCHMARK(BM_FrontalSolve)->Arg(25)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
