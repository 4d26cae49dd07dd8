// Speed of the REMUS-100 model on CVODE alone, as floe-sim drives it: a 20 Hz
// controller changes the command every 0.05 s, so CVODE restarts (order 1,
// fresh Jacobian) at every tick. Counters: sim_per_cpu_s = simulated seconds
// per CPU second of this thread (goal >= 1000; the meaningful figure on the
// shared machine), sim_per_wall_s = the same per wall second (includes time
// the scheduler gave to other processes). Accuracy counters: max position / attitude error
// vs the shared reference scenarios (a, b) and, for the 20 Hz sinusoidal
// mission, vs the same mission integrated at rtol = atol = 1e-12.
//
//   build-vehicle/bin/vehicle_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "floe/core/angles.hpp"
#include "floe/core/csv.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/replay.hpp"

namespace {

using floe::core::ActuatorCommand;
using floe::core::deg_to_rad;
using namespace floe::vehicle;

constexpr double kTick = 0.05;       // s, 20 Hz controller
constexpr double kMissionS = 60.0;   // s simulated per iteration

VehicleState start() {
  VehicleState x = VehicleState::Zero();
  x[kZ] = 10.0;
  return x;
}

// A command that changes at every tick: combined sinusoidal rudder, stern
// plane and rpm (the controller's outputs during a lawnmower leg).
ActuatorCommand mission_command(double t) {
  return {deg_to_rad(10.0) * std::sin(2.0 * floe::core::kPi * t / 20.0),
          deg_to_rad(5.0) * std::sin(2.0 * floe::core::kPi * t / 13.0),
          1200.0 + 100.0 * std::sin(2.0 * floe::core::kPi * t / 7.0)};
}

// The 20 Hz mission as replay rows (ticks at k * 0.05 s).
std::vector<InputRow> mission_rows() {
  std::vector<InputRow> rows;
  const int ticks = static_cast<int>(std::lround(kMissionS / kTick));
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * kTick;
    const ActuatorCommand c = mission_command(t);
    rows.push_back({t, c.rudder_rad, c.stern_rad, c.rpm});
  }
  return rows;
}

struct Accuracy {
  double ref_pos = NAN, ref_att = NAN;          // vs shared reference a and b (m, rad)
  double mission_pos = NAN, mission_att = NAN;  // 20 Hz mission vs 1e-12 (m, rad)
};

void max_errors(const std::vector<ReplayRow>& a, const std::vector<std::vector<double>>& b, int offset, double& pos,
                double& att) {
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    for (int k = 0; k < 6; ++k) {
      const double e = std::abs(a[i].state[k] - b[i][static_cast<std::size_t>(k + offset)]);
      (k < 3 ? pos : att) = std::max(k < 3 ? pos : att, e);
    }
}

Accuracy accuracy(const IntegratorOptions& o) {
  static std::map<std::string, Accuracy> cache;
  char key[64];
  std::snprintf(key, sizeof key, "%d/%g/%g", static_cast<int>(o.method), o.rtol, o.atol);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const Remus100 model;
  Accuracy acc;
  const std::string dir = std::string(FLOE_SHARED_DIR) + "/reference/remus100/";
  if (std::ifstream(dir + "scenario_b_outputs.csv").good()) {
    acc.ref_pos = acc.ref_att = 0.0;
    for (const std::string id : {"a", "b"}) {
      const auto in = floe::core::read_numeric_csv(dir + "scenario_" + id + "_inputs.csv", {"t", "rudder_deg", "stern_deg", "rpm"});
      std::vector<InputRow> rows;
      for (const auto& r : in.rows) rows.push_back({r[0], deg_to_rad(r[1]), deg_to_rad(r[2]), r[3]});
      const auto out = floe::core::read_numeric_csv(dir + "scenario_" + id + "_outputs.csv", {"t", "x"});
      max_errors(replay(model, o, start(), rows), out.rows, 1, acc.ref_pos, acc.ref_att);
    }
  }
  const auto rows = mission_rows();
  const auto truth = replay(model, IntegratorOptions{IntegratorOptions::Method::Bdf, 1e-12, 1e-12}, start(), rows);
  std::vector<std::vector<double>> truth_rows;
  for (const auto& r : truth) truth_rows.emplace_back(r.state.data(), r.state.data() + 6);
  acc.mission_pos = acc.mission_att = 0.0;
  max_errors(replay(model, o, start(), rows), truth_rows, 0, acc.mission_pos, acc.mission_att);
  cache[key] = acc;
  return acc;
}

void BM_Mission20Hz(benchmark::State& state, IntegratorOptions::Method method, double rtol, double atol) {
  const Remus100 model;
  const IntegratorOptions o{method, rtol, atol};
  const int ticks = static_cast<int>(std::lround(kMissionS / kTick));
  VehicleIntegrator::Stats stats;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start_wall = std::chrono::steady_clock::now();
    VehicleIntegrator integ(model, o, start(), 0.0);
    for (int k = 0; k < ticks; ++k) {
      integ.set_command(mission_command(k * kTick));
      integ.advance_to((k + 1) * kTick);
    }
    benchmark::DoNotOptimize(integ.state().data());
    stats = integ.stats();
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count();
  }
  // kIsRate divides by the CPU time (no UseRealTime()).
  state.counters["sim_per_cpu_s"] =
      benchmark::Counter(kMissionS * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sim_per_wall_s"] = kMissionS * static_cast<double>(state.iterations()) / wall_s;
  state.counters["steps_per_s"] = static_cast<double>(stats.steps) / kMissionS;
  state.counters["rhs_per_s"] = static_cast<double>(stats.rhs_evals) / kMissionS;
  state.counters["jac_per_s"] = static_cast<double>(stats.jac_evals) / kMissionS;
  state.counters["reinits"] = static_cast<double>(stats.reinits);
  const Accuracy acc = accuracy(o);
  state.counters["ref_pos_err_m"] = acc.ref_pos;
  state.counters["ref_att_err_rad"] = acc.ref_att;
  state.counters["mission_pos_err_m"] = acc.mission_pos;
  state.counters["mission_att_err_rad"] = acc.mission_att;
}

using M = IntegratorOptions::Method;
BENCHMARK_CAPTURE(BM_Mission20Hz, bdf_rtol1e-6_atol1e-6, M::Bdf, 1e-6, 1e-6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, bdf_rtol1e-6_atol1e-8, M::Bdf, 1e-6, 1e-8)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, bdf_rtol1e-8_atol1e-8, M::Bdf, 1e-8, 1e-8)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, bdf_rtol1e-10_atol1e-10, M::Bdf, 1e-10, 1e-10)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, adams_rtol1e-6_atol1e-6, M::Adams, 1e-6, 1e-6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, adams_rtol1e-6_atol1e-8, M::Adams, 1e-6, 1e-8)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission20Hz, adams_rtol1e-10_atol1e-10, M::Adams, 1e-10, 1e-10)->Unit(benchmark::kMillisecond);

// One right-hand-side evaluation at a cruising, turning, pitching state.
void BM_Derivative(benchmark::State& state) {
  const Remus100 model({}, OceanCurrent{0.2, 1.0});
  VehicleState x;  // [x y z phi theta psi u v w p q r delta_r delta_s n]
  x << 0, 0, 10, 0.02, -0.1, 0.5, 1.9, -0.1, 0.05, 0.01, -0.02, 0.07, 0.1, 0.05, 1200;
  const ActuatorCommand cmd{0.12, 0.04, 1250};
  VehicleState xdot;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    model.derivative(x.data(), cmd, xdot.data());
    benchmark::DoNotOptimize(xdot.data());
  }
}
BENCHMARK(BM_Derivative);

}  // namespace

BENCHMARK_MAIN();
