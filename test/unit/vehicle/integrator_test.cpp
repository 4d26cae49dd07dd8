// CVODE integration: replay against the reference trajectories, the spec's
// steady-state performance, energy decay, signs, and the integrator's contract.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "floe/core/csv.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/replay.hpp"
#include "test_support.hpp"

namespace floe::vehicle {
namespace {

using floe::core::ActuatorCommand;
using floe::core::deg_to_rad;

struct ReplayErrors {
  double position = 0, attitude = 0, velocity = 0, rates = 0;   // m, rad, m/s, rad/s
  double fins = 0, rpm = 0;                                     // rad, rpm
};

// Replays scenario <id> and compares every row with the reference outputs and actuators.
ReplayErrors replay_scenario(const std::string& id, const IntegratorOptions& options) {
  const std::string dir = test::reference_dir();
  const auto inputs = test::load_inputs(dir + "scenario_" + id + "_inputs.csv");
  const auto outputs = floe::core::read_numeric_csv(
      dir + "scenario_" + id + "_outputs.csv", {"t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"});
  const auto actuators =
      floe::core::read_numeric_csv(dir + "scenario_" + id + "_actuators.csv", {"t", "delta_r_rad", "delta_s_rad", "n_rpm"});
  const Remus100 model;
  const auto rows = replay(model, options, test::reference_initial_state(), inputs);
  EXPECT_EQ(rows.size(), outputs.rows.size());
  EXPECT_EQ(rows.size(), actuators.rows.size());
  ReplayErrors e;
  const std::size_t n = std::min({rows.size(), outputs.rows.size(), actuators.rows.size()});
  static const char* const names[12] = {"x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"};
  for (std::size_t i = 0; i < n; ++i) {
    const auto& ref = outputs.rows[i];
    EXPECT_DOUBLE_EQ(rows[i].t, ref[outputs.column("t")]);
    for (int k = 0; k < 12; ++k) {
      const double err = std::abs(rows[i].state[k] - ref[outputs.column(names[k])]);
      double& slot = k < 3 ? e.position : k < 6 ? e.attitude : k < 9 ? e.velocity : e.rates;
      slot = std::max(slot, err);
    }
    const auto& act = actuators.rows[i];
    e.fins = std::max({e.fins, std::abs(rows[i].state[kDeltaR] - act[actuators.column("delta_r_rad")]),
                       std::abs(rows[i].state[kDeltaS] - act[actuators.column("delta_s_rad")])});
    e.rpm = std::max(e.rpm, std::abs(rows[i].state[kRpm] - act[actuators.column("n_rpm")]));
  }
  std::cout << "[ scenario " << id << (options.method == IntegratorOptions::Method::Bdf ? " bdf" : " adams") << " rtol "
            << options.rtol << " atol " << options.atol << " ] max |err|: position " << e.position << " m, attitude " << e.attitude
            << " rad, velocity " << e.velocity << " m/s, rates " << e.rates << " rad/s, fins " << e.fins
            << " rad, rpm " << e.rpm << "\n";
  return e;
}

std::string missing_scenario(const std::string& id) {
  return test::missing_reference(
      {"scenario_" + id + "_inputs.csv", "scenario_" + id + "_outputs.csv", "scenario_" + id + "_actuators.csv"});
}

class ScenarioReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioReplay, MatchesReferenceAtTightTolerance) {
  const std::string id = GetParam();
  const std::string missing = missing_scenario(id);
  if (!missing.empty()) GTEST_SKIP() << missing;
  for (const auto method : {IntegratorOptions::Method::Bdf, IntegratorOptions::Method::Adams}) {
    const ReplayErrors e = replay_scenario(id, IntegratorOptions{method, 1e-10, 1e-10});
    // The task's acceptance bounds ...
    EXPECT_LE(e.position, 0.01);
    EXPECT_LE(e.attitude, 0.001);
    // ... and what this implementation achieves (measured <= 5.3e-8 m, 2.3e-9 rad,
    // 6e-9 m/s, 1.1e-8 rad/s, 1.8e-9 rad fin angle, 1e-6 rpm).
    EXPECT_LE(e.position, 1e-6);
    EXPECT_LE(e.attitude, 1e-7);
    EXPECT_LE(e.velocity, 1e-7);
    EXPECT_LE(e.rates, 1e-7);
    EXPECT_LE(e.fins, 1e-8);
    EXPECT_LE(e.rpm, 1e-5);
  }
}

TEST_P(ScenarioReplay, MissionToleranceStaysWellInsideTheBounds) {
  const std::string id = GetParam();
  const std::string missing = missing_scenario(id);
  if (!missing.empty()) GTEST_SKIP() << missing;
  // The benchmark's mission setting (rtol = atol = 1e-6): measured <= 1.9e-4 m, 4.3e-6 rad.
  for (const auto method : {IntegratorOptions::Method::Bdf, IntegratorOptions::Method::Adams}) {
    const ReplayErrors e = replay_scenario(id, IntegratorOptions{method, 1e-6, 1e-6});
    EXPECT_LE(e.position, 1e-3);
    EXPECT_LE(e.attitude, 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(Reference, ScenarioReplay, ::testing::Values("a", "b"));

// ---- steady states (spec §9) -------------------------------------------------

VehicleState run(const Remus100& model, const ActuatorCommand& cmd, double duration,
                 const VehicleState& x0 = test::reference_initial_state()) {
  const IntegratorOptions o{IntegratorOptions::Method::Bdf, 1e-9, 1e-9};
  VehicleIntegrator integ(model, o, x0, 0.0);
  integ.set_command(cmd);
  integ.advance_to(duration);
  return integ.state();
}

TEST(Remus100Steady, SurgeSpeedMatchesTheSpecTable) {
  const Remus100 model;
  const struct {
    double rpm, u, phi_deg;
  } table[] = {{1000, 1.6741, 0.438}, {1200, 2.0093, 0.631}, {1525, 2.5536, 1.019}, {500, 0.8314, 0.111}};
  for (const auto& row : table) {
    const VehicleState x = run(model, {0, 0, row.rpm}, 150.0);
    EXPECT_NEAR(x[kU], row.u, 1e-3) << row.rpm << " rpm";
    EXPECT_NEAR(floe::core::rad_to_deg(x[kPhi]), row.phi_deg, 2e-3) << row.rpm << " rpm";
    EXPECT_NEAR(x[kRpm], row.rpm, 1e-6);
  }
}

TEST(Remus100Steady, TurningCircleAt1200RpmTenDegreesRudder) {
  const Remus100 model;
  const VehicleState x = run(model, {deg_to_rad(10.0), 0, 1200}, 120.0);
  EXPECT_NEAR(x[kR], 0.0767, 2e-4);
  EXPECT_NEAR(x[kV], -0.186, 2e-3);
  EXPECT_NEAR(x.segment<3>(kU).norm(), 1.99, 1e-2);
  EXPECT_GT(x[kPsi], 2.0 * floe::core::kPi);  // unwrapped, turning to starboard
}

TEST(Remus100Steady, PositiveSternPlaneDives) {
  const Remus100 model;
  // Spec §9: theta ~ -12.7 deg and a 0.42 m/s dive at 1200 rpm, delta_s = +5 deg.
  const VehicleState x = run(model, {0, deg_to_rad(5.0), 1200}, 60.0);
  const VehicleState f = model.derivative(x, {0, deg_to_rad(5.0), 1200});
  EXPECT_LT(x[kTheta], 0.0);
  EXPECT_NEAR(floe::core::rad_to_deg(x[kTheta]), -12.7, 0.1);
  EXPECT_NEAR(f[kZ], 0.42, 0.01);
  EXPECT_GT(x[kZ], 10.0 + 15.0);
}

TEST(Remus100Steady, AccelerationFromRestSinksAQuarterMetre) {
  // Spec §8: the CG-below-CO coupling pitches the nose down briefly.
  const Remus100 model;
  const IntegratorOptions o{IntegratorOptions::Method::Bdf, 1e-9, 1e-9};
  VehicleIntegrator integ(model, o, test::reference_initial_state(), 0.0);
  integ.set_command({0, 0, 1000});
  double z_max = 0;
  for (int k = 1; k <= 300; ++k) {
    integ.advance_to(0.1 * k);
    z_max = std::max(z_max, integ.state()[kZ]);
  }
  EXPECT_NEAR(z_max - 10.0, 0.25, 0.05);
}

TEST(Remus100Energy, MechanicalEnergyDecaysWithoutThrust) {
  // E = 0.5 nu^T M nu + V(eta): its rate is nu^T (tau_ld + tau_cf - D nu) <= 0
  // with no thrust and fins at zero (C is skew-symmetric).
  const Remus100 model;
  VehicleState x;  // moving, rolled and pitched; propeller stopped, fins at zero
  x << 0, 0, 10, 0.3, -0.2, 0, 1.8, 0.3, -0.2, 0.4, 0.1, -0.2, 0, 0, 0;
  auto energy = [&](const VehicleState& s) {
    const Vector6d nu = s.segment<6>(kU);
    return 0.5 * nu.dot(model.mass_matrix() * nu) + model.restoring_potential(s.head<6>());
  };
  const IntegratorOptions o{IntegratorOptions::Method::Bdf, 1e-10, 1e-10};
  VehicleIntegrator integ(model, o, x, 0.0);
  const double e0 = energy(x);
  double prev = e0;
  for (int k = 1; k <= 600; ++k) {
    integ.advance_to(0.1 * k);
    const double e = energy(integ.state());
    EXPECT_LE(e, prev + 1e-9 * e0) << "t = " << 0.1 * k;
    prev = e;
  }
  EXPECT_LT(prev, 0.2 * e0);
}

TEST(Remus100Current, VehicleAtRestInTheWaterDriftsWithTheCurrent) {
  // nu = nu_c gives nu_r = 0: no hydrodynamic force, so the vehicle moves
  // with the water at V_c toward beta_c.
  const double vc = 0.4, beta = deg_to_rad(120.0);
  const Remus100 model({}, OceanCurrent{vc, beta});
  VehicleState x = test::reference_initial_state();
  x[kPsi] = 0.5;
  x[kU] = vc * std::cos(beta - 0.5);
  x[kV] = vc * std::sin(beta - 0.5);
  const VehicleState end = run(model, {}, 50.0, x);
  EXPECT_NEAR(end[kX], vc * std::cos(beta) * 50.0, 1e-7);
  EXPECT_NEAR(end[kY], vc * std::sin(beta) * 50.0, 1e-7);
  EXPECT_NEAR(end[kZ], 10.0, 1e-9);
  EXPECT_NEAR(end[kPsi], 0.5, 1e-9);
}

// ---- the integrator's contract -------------------------------------------------

TEST(VehicleIntegrator, ReinitsOnlyWhenTheCommandChanges) {
  const Remus100 model;
  VehicleIntegrator integ(model, {}, test::reference_initial_state(), 2.0);
  EXPECT_EQ(integ.time(), 2.0);
  integ.set_command({0, 0, 1000});  // before any step: no restart needed
  integ.advance_to(3.0);
  integ.set_command({0, 0, 1000});
  integ.advance_to(4.0);
  EXPECT_EQ(integ.stats().reinits, 0);
  integ.set_command({0.1, 0, 1000});
  integ.advance_to(4.0);  // no time passes: nothing happens yet
  EXPECT_EQ(integ.stats().reinits, 0);
  integ.advance_to(5.0);
  EXPECT_EQ(integ.stats().reinits, 1);
  EXPECT_EQ(integ.time(), 5.0);
  EXPECT_GT(integ.stats().steps, 10);
  EXPECT_GT(integ.stats().rhs_evals, integ.stats().steps);
  EXPECT_GT(integ.stats().jac_evals, 0);  // BDF: Newton with a DQ Jacobian
  EXPECT_THROW(integ.advance_to(4.5), std::invalid_argument);
  EXPECT_THROW(integ.advance_to(std::nan("")), std::invalid_argument);
  // Commands are clamped to the limits.
  integ.set_command({1.0, -1.0, 5000});
  EXPECT_EQ(integ.command().rudder_rad, deg_to_rad(15.0));
  EXPECT_EQ(integ.command().rpm, 1525.0);
}

TEST(VehicleIntegrator, AdamsUsesNoJacobianAndAgreesWithBdf) {
  const Remus100 model;
  VehicleIntegrator a(model, IntegratorOptions{IntegratorOptions::Method::Adams, 1e-10, 1e-10},
                      test::reference_initial_state(), 0.0);
  VehicleIntegrator b(model, IntegratorOptions{IntegratorOptions::Method::Bdf, 1e-10, 1e-10},
                      test::reference_initial_state(), 0.0);
  for (int k = 0; k < 200; ++k) {  // 20 Hz commands, a restart at every tick
    const ActuatorCommand c{0.2 * std::sin(0.3 * k), 0.1 * std::cos(0.2 * k), 1000.0 + 5.0 * k};
    a.set_command(c);
    b.set_command(c);
    a.advance_to(0.05 * (k + 1));
    b.advance_to(0.05 * (k + 1));
  }
  EXPECT_EQ(a.stats().jac_evals, 0);
  EXPECT_EQ(a.stats().reinits, 199);
  EXPECT_LT((a.state() - b.state()).head<12>().cwiseAbs().maxCoeff(), 1e-7);
}

TEST(VehicleIntegrator, StepsInTheCommandAreResolvedExactly) {
  // Splitting an interval at arbitrary times without a command change must
  // not change the result beyond the tolerance; the state at a command step
  // equals the state of a run that stops there.
  const Remus100 model;
  const IntegratorOptions o{IntegratorOptions::Method::Bdf, 1e-11, 1e-11};
  VehicleIntegrator a(model, o, test::reference_initial_state(), 0.0);
  VehicleIntegrator b(model, o, test::reference_initial_state(), 0.0);
  a.set_command({0, 0, 1200});
  b.set_command({0, 0, 1200});
  a.advance_to(5.0);
  for (double t = 0.37; t < 5.0; t += 0.37) b.advance_to(t);
  b.advance_to(5.0);
  EXPECT_LT((a.state() - b.state()).head<12>().cwiseAbs().maxCoeff(), 1e-8);
  a.set_command({0.1, 0, 1200});
  b.set_command({0.1, 0, 1200});
  a.advance_to(7.0);
  b.advance_to(7.0);
  EXPECT_LT((a.state() - b.state()).head<12>().cwiseAbs().maxCoeff(), 1e-8);
}

TEST(VehicleIntegrator, ResetMoveAndFailureReporting) {
  const Remus100 model;
  VehicleIntegrator integ(model, {}, test::reference_initial_state(), 0.0);
  integ.set_command({0, 0, 1000});
  integ.advance_to(10.0);
  const VehicleState at10 = integ.state();
  integ.reset(test::reference_initial_state(), 0.0);
  EXPECT_EQ(integ.stats().steps, 0);
  EXPECT_EQ(integ.time(), 0.0);
  integ.advance_to(10.0);
  EXPECT_LT((integ.state() - at10).cwiseAbs().maxCoeff(), 1e-9);

  VehicleIntegrator moved(std::move(integ));
  moved.advance_to(11.0);
  EXPECT_EQ(moved.time(), 11.0);
  EXPECT_GT(moved.state()[kX], 10.0);
  EXPECT_NEAR(moved.motion_state().nu[0], moved.state()[kU], 0.0);

  IntegratorOptions tiny;
  tiny.max_steps = 3;
  VehicleIntegrator starved(model, tiny, test::reference_initial_state(), 0.0);
  starved.set_command({0, 0, 1000});
  try {
    starved.advance_to(100.0);
    FAIL() << "expected a CVODE failure";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
  EXPECT_GT(starved.time(), 0.0);
  EXPECT_LT(starved.time(), 100.0);

  EXPECT_THROW(VehicleIntegrator(model, IntegratorOptions{IntegratorOptions::Method::Bdf, -1.0, 1e-8, 10, 0.0},
                                 test::reference_initial_state(), 0.0),
               std::invalid_argument);
}

TEST(Replay, RejectsNonIncreasingTimesAndStartsAtTheFirstRow) {
  const Remus100 model;
  EXPECT_THROW(replay(model, {}, test::reference_initial_state(), {{0, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}}),
               std::invalid_argument);
  const auto rows = replay(model, {}, test::reference_initial_state(), {{3.0, 0, 0, 1000}, {4.0, 0, 0, 0}});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t, 3.0);
  EXPECT_EQ(rows[0].state, test::reference_initial_state());  // before row 0's command applies
  EXPECT_GT(rows[1].state[kRpm], 600.0);                         // 1000 (1 - e^-1)
  EXPECT_NEAR(rows[1].state[kRpm], 1000.0 * (1.0 - std::exp(-1.0)), 1e-4);
  EXPECT_TRUE(replay(model, {}, test::reference_initial_state(), {}).empty());
}

}  // namespace
}  // namespace floe::vehicle
