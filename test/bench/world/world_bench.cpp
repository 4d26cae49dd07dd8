// World hot paths: what the simulator calls every tick and what a run pays once.
#include <benchmark/benchmark.h>

#include <vector>

#include "floe/core/random.hpp"
#include "floe/world/safety.hpp"
#include "floe/world/world.hpp"

using namespace floe::world;

namespace {

std::vector<Eigen::Vector3d> random_points(int n) {
  floe::core::Rng rng(1);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) q = {300.0 * rng.uniform(), 300.0 * rng.uniform(), 30.0 * rng.uniform()};
  return p;
}

const World& paper_world() {
  static const World w = build_world(WorldConfig{}, 1);
  return w;
}

void BM_DraftLookup(benchmark::State& state) {
  const IceCanopy& ice = paper_world().ice;
  const auto pts = random_points(1024);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = pts[i++ & 1023];
    benchmark::DoNotOptimize(ice.draft(p.x(), p.y()));
  }
}
BENCHMARK(BM_DraftLookup);

void BM_ChlaValue(benchmark::State& state) {
  const ChlaField& chla = paper_world().chla;
  const auto pts = random_points(1024);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(chla.value(pts[i++ & 1023]));
}
BENCHMARK(BM_ChlaValue);

void BM_RidgeDistance(benchmark::State& state) {
  const Ridge& ridge = paper_world().ridges[0];
  const auto pts = random_points(1024);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ridge.distance(pts[i++ & 1023]));
}
BENCHMARK(BM_RidgeDistance);

// One 20 Hz tick of the monitor on the paper's world, along a 2 m/s line at
// 12 m depth (no episode changes on most ticks: the common case).
void BM_SafetyCheckPerTick(benchmark::State& state) {
  SafetyMonitor monitor(paper_world());
  double t = 0.0;
  for (auto _ : state) {
    t += 0.05;
    const double s = std::fmod(2.0 * t, 400.0);
    benchmark::DoNotOptimize(monitor.check(t, Eigen::Vector3d(20.0 + 0.6 * s, 20.0 + 0.6 * s, 12.0)));
  }
}
BENCHMARK(BM_SafetyCheckPerTick);

void BM_FractalGeneration300m2m(benchmark::State& state) {
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(IceCanopy::generate_fractal({}, MissionBox{}, 2.0, ++seed));
}
BENCHMARK(BM_FractalGeneration300m2m)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
