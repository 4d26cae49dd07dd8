// One control tick of floe-control: reference + guidance + autopilot.
#include <benchmark/benchmark.h>

#include "floe/control/autopilot.hpp"
#include "floe/control/failsafe.hpp"
#include "floe/control/guidance.hpp"
#include "floe/control/reference.hpp"

namespace {

floe::core::MotionState state_near(const Eigen::Vector3d& p) {
  floe::core::MotionState s;
  s.eta.head<3>() = p + Eigen::Vector3d(1.2, -0.8, 0.4);
  s.eta(3) = 0.01;
  s.eta(4) = -0.02;
  s.eta(5) = 0.8;
  s.nu << 1.9, -0.05, 0.02, 0.001, -0.003, 0.02;
  return s;
}

void BM_GuidanceAndAutopilot(benchmark::State& st) {
  floe::control::ConstantBearingGuidance guidance;
  floe::control::Autopilot autopilot;
  const Eigen::Vector3d p_ref(60, 60, 12), v_ref(1.4, 1.4, 0);
  floe::core::MotionState s = state_near(p_ref);
  for (auto _ : st) {
    const auto g = guidance.update(s.eta.head<3>(), p_ref, v_ref, 0.05);
    const auto c = autopilot.update(s, g, 0.05);
    benchmark::DoNotOptimize(c);
    s.eta(5) += 1e-9;  // keep the inputs from being hoisted
  }
}
BENCHMARK(BM_GuidanceAndAutopilot);

void BM_ScriptedReferenceLawnmower(benchmark::State& st) {
  floe::control::ScriptedReferenceSpec spec;
  spec.kind = floe::control::ReferenceKind::lawnmower;
  spec.spacing = 20.0;  // 16 legs, 31 segments: the segment search matters
  const floe::control::ScriptedReference ref(spec);
  double t = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(ref.at(t));
    t += 0.05;
    if (t > 2000) t = 0;
  }
}
BENCHMARK(BM_ScriptedReferenceLawnmower);

// Engaging the failsafe: the depth target and the choice of the loiter
// circle over the candidate grid (the paper's box and ridges).
void BM_FailsafeEngage(benchmark::State& st) {
  floe::control::UnderIceFailsafe f({}, floe::world::MissionBox{}, floe::world::paper_ridges());
  floe::core::MotionState s = state_near(Eigen::Vector3d(150, 150, 10));
  for (auto _ : st) {
    f.engage(0.0, s, 3.0);
    benchmark::DoNotOptimize(f.centre());
    s.eta(5) += 0.1;
  }
}
BENCHMARK(BM_FailsafeEngage)->Unit(benchmark::kMillisecond);

// One failsafe tick once engaged (the circle re-checked, the course computed).
void BM_FailsafeUpdate(benchmark::State& st) {
  floe::control::UnderIceFailsafe f({}, floe::world::MissionBox{}, floe::world::paper_ridges());
  floe::core::MotionState s = state_near(Eigen::Vector3d(150, 150, 10));
  f.engage(0.0, s, 3.0);
  double t = 0.0;
  for (auto _ : st) {
    t += 0.05;
    benchmark::DoNotOptimize(f.update(t, s, 3.0));
  }
}
BENCHMARK(BM_FailsafeUpdate);

}  // namespace

BENCHMARK_MAIN();
