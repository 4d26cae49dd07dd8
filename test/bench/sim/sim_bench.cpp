// The simulator alone (no LCM): REMUS-100 on CVODE with a command change
// every 0.05 s (a 20 Hz controller), the paper's world, the sensors at
// their rates and the safety monitor every step - what floe-sim does per
// tick. Reports simulated seconds per wall second (items_per_second).
#include <benchmark/benchmark.h>

#include <cmath>

#include "floe/vehicle/config.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/world/safety.hpp"
#include "floe/world/sensors.hpp"
#include "floe/world/world.hpp"

namespace {

void simulate(benchmark::State& state, floe::vehicle::IntegratorOptions::Method method, double tol) {
  const floe::world::World world = floe::world::build_world(floe::world::WorldConfig{}, floe::world::world_seed(6));
  const floe::vehicle::Remus100 model;
  floe::vehicle::IntegratorOptions options;
  options.method = method;
  options.rtol = options.atol = tol;
  floe::vehicle::VehicleState x0 = floe::vehicle::default_initial_state();
  x0[floe::vehicle::kX] = 20;
  x0[floe::vehicle::kY] = 20;
  x0[floe::vehicle::kZ] = 12;
  x0[floe::vehicle::kU] = 2.0;
  x0[floe::vehicle::kRpm] = 1200;
  floe::world::SensorConfig sensors;
  const double mission_s = 60.0, dt = 0.05;
  for (auto _ : state) {
    floe::vehicle::VehicleIntegrator integrator(model, options, x0, 0.0);
    floe::world::SafetyMonitor monitor(world);
    floe::world::ChlaSensor chla(sensors.chla, 1);
    floe::world::Dvl dvl(sensors.dvl, 2);
    floe::world::RidgeDetector ridges(sensors.ridges);
    floe::world::NavigationSensor nav(sensors.navigation, 3);
    int k = 0;
    for (double t = dt; t <= mission_s + 1e-9; t += dt, ++k) {
      floe::core::ActuatorCommand cmd;
      cmd.rpm = 1200 + 200 * std::sin(0.1 * t);
      cmd.rudder_rad = 0.15 * std::sin(0.2 * t);
      cmd.stern_rad = 0.05 * std::sin(0.13 * t);
      integrator.set_command(cmd);
      integrator.advance_to(t);
      const auto truth = integrator.motion_state();
      benchmark::DoNotOptimize(nav.measure(truth, t));
      benchmark::DoNotOptimize(monitor.check(t, truth.eta.head<3>()));
      if (k % 100 == 0) benchmark::DoNotOptimize(chla.measure(world.chla, truth, t));
      if (k % 20 == 0) {
        benchmark::DoNotOptimize(dvl.measure(world.ice, truth, t));
        benchmark::DoNotOptimize(ridges.detect(world.ridges, truth, t));
      }
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * mission_s));  // simulated seconds
}

void BM_SimulatorAdams1e6(benchmark::State& s) { simulate(s, floe::vehicle::IntegratorOptions::Method::Adams, 1e-6); }
void BM_SimulatorBdf1e6(benchmark::State& s) { simulate(s, floe::vehicle::IntegratorOptions::Method::Bdf, 1e-6); }
BENCHMARK(BM_SimulatorAdams1e6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SimulatorBdf1e6)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
