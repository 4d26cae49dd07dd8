// The `vehicle` YAML block and the real `floe vehicle replay` binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/vehicle/config.hpp"
#include "test_support.hpp"

namespace floe::vehicle {
namespace {

using floe::core::ConfigDocument;
using floe::core::ConfigError;
using floe::core::deg_to_rad;

VehicleConfig load(const std::string& yaml) {
  const auto doc = ConfigDocument::from_string(yaml, "run.yaml");
  VehicleConfig c;
  load_vehicle_config(doc.section("vehicle"), c);
  return c;
}

std::string config_error(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleConfig, DefaultsAreTheReferenceStart) {
  const VehicleConfig c = load("vehicle: {}\n");
  EXPECT_EQ(c.initial, test::reference_initial_state());
  EXPECT_EQ(c.integrator.method, IntegratorOptions::Method::Bdf);
  EXPECT_EQ(c.integrator.rtol, 1e-8);
  EXPECT_EQ(c.integrator.atol, 1e-8);
  EXPECT_EQ(c.integrator.max_steps, 100000);
  EXPECT_EQ(c.current.speed, 0.0);
}

TEST(VehicleConfig, ReadsEveryKey) {
  const VehicleConfig c = load(R"(
vehicle:
  initial: {position: [1, 2, 30], attitude_deg: [5, -10, 90], velocity: [1.5, 0.1, 0, 0.01, 0, 0.02],
            actuators: {rudder_deg: 5, stern_deg: -3, rpm: 800}}
  integrator: {method: adams, rtol: 1.0e-6, atol: 1.0e-7, max_steps: 500, max_step: 0.5}
  current: {speed: 0.3, direction_deg: 45}
)");
  EXPECT_EQ(c.initial[kX], 1.0);
  EXPECT_EQ(c.initial[kZ], 30.0);
  EXPECT_DOUBLE_EQ(c.initial[kTheta], deg_to_rad(-10.0));
  EXPECT_DOUBLE_EQ(c.initial[kPsi], deg_to_rad(90.0));
  EXPECT_EQ(c.initial[kU], 1.5);
  EXPECT_EQ(c.initial[kR], 0.02);
  EXPECT_DOUBLE_EQ(c.initial[kDeltaR], deg_to_rad(5.0));
  EXPECT_DOUBLE_EQ(c.initial[kDeltaS], deg_to_rad(-3.0));
  EXPECT_EQ(c.initial[kRpm], 800.0);
  EXPECT_EQ(c.integrator.method, IntegratorOptions::Method::Adams);
  EXPECT_EQ(c.integrator.rtol, 1e-6);
  EXPECT_EQ(c.integrator.atol, 1e-7);
  EXPECT_EQ(c.integrator.max_steps, 500);
  EXPECT_EQ(c.integrator.max_step, 0.5);
  EXPECT_EQ(c.current.speed, 0.3);
  EXPECT_DOUBLE_EQ(c.current.direction, deg_to_rad(45.0));
}

TEST(VehicleConfig, RejectsBadValuesWithOneLineNamingTheKey) {
  EXPECT_NE(config_error("vehicle: {integrator: {rtol: 0}}").find("run.yaml: vehicle.integrator.rtol: expected"),
            std::string::npos);
  EXPECT_NE(config_error("vehicle: {integrator: {method: rk4}}").find("vehicle.integrator.method: expected one of bdf, adams"),
            std::string::npos);
  EXPECT_NE(config_error("vehicle: {initial: {attitude_deg: [0, 90, 0]}}").find("vehicle.initial.attitude_deg"),
            std::string::npos);
  EXPECT_NE(config_error("vehicle: {initial: {actuators: {rpm: 2000}}}").find("vehicle.initial.actuators.rpm"),
            std::string::npos);
  EXPECT_NE(config_error("vehicle: {initial: {position: [0, 0]}}").find("vehicle.initial.position"), std::string::npos);
  EXPECT_NE(config_error("vehicle: {current: {speed: -1}}").find("vehicle.current.speed"), std::string::npos);
  EXPECT_NE(config_error("vehicle: {current: {sped: 1}}").find("vehicle.current.sped: expected a known key"),
            std::string::npos);
  EXPECT_NE(config_error("vehicle: {mass: 31.9}").find("vehicle.mass: expected a known key"), std::string::npos);
  EXPECT_NE(config_error("vehicle: {integrator: {max_steps: 0}}").find("vehicle.integrator.max_steps"),
            std::string::npos);
}

// ---- the CLI binary --------------------------------------------------------

using test::RunResult;
class VehicleCli : public test::FloeCli {};

TEST_F(VehicleCli, ReplaysScenarioAAndMatchesTheReference) {
  const std::string missing = test::missing_reference({"scenario_a_inputs.csv", "scenario_a_outputs.csv"});
  if (!missing.empty()) GTEST_SKIP() << missing;
  const std::string out = dir_ + "/states.csv";
  const RunResult r = run("vehicle replay '" + test::reference_dir() + "scenario_a_inputs.csv' --rtol 1e-10 --atol 1e-10 --out '" +
                          out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> cols{"t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"};
  const auto got = floe::core::read_numeric_csv(out, cols);
  const auto ref = floe::core::read_numeric_csv(test::reference_dir() + "scenario_a_outputs.csv", cols);
  EXPECT_EQ(got.header, cols);
  ASSERT_EQ(got.rows.size(), ref.rows.size());
  double pos = 0, ang = 0;
  for (std::size_t i = 0; i < got.rows.size(); ++i) {
    EXPECT_DOUBLE_EQ(got.rows[i][0], ref.rows[i][0]);
    for (int k = 1; k <= 3; ++k) pos = std::max(pos, std::abs(got.rows[i][k] - ref.rows[i][k]));
    for (int k = 4; k <= 6; ++k) ang = std::max(ang, std::abs(got.rows[i][k] - ref.rows[i][k]));
  }
  EXPECT_LE(pos, 1e-6);
  EXPECT_LE(ang, 1e-7);
}

TEST_F(VehicleCli, ConfigAndInitialOptionsApply) {
  const std::string inputs = write("in.csv", "t,rudder_deg,stern_deg,rpm\n0,0,0,0\n1,0,0,0\n");
  const std::string cfg = write("run.yaml", "other: {x: 1}\nvehicle:\n  current: {speed: 0.5, direction_deg: 90}\n  initial: {position: [0, 0, 7]}\n");
  // At rest in a 0.5 m/s eastward current the water pushes the hull east.
  RunResult r = run("vehicle replay '" + inputs + "' --config '" + cfg + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  auto table = floe::core::parse_numeric_csv(r.out, "stdout", {"t", "y", "z"});
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0][table.column("z")], 7.0);
  EXPECT_GT(table.rows[1][table.column("y")], 0.0);
  r = run("vehicle replay '" + inputs + "' --initial '1,2,3,0,0,0.5,1.5,0,0,0,0,0'");
  ASSERT_EQ(r.code, 0) << r.err;
  table = floe::core::parse_numeric_csv(r.out, "stdout", {"t", "x", "psi"});
  EXPECT_EQ(table.rows[0][table.column("x")], 1.0);
  EXPECT_EQ(table.rows[0][table.column("psi")], 0.5);
  EXPECT_GT(table.rows[1][table.column("x")], 1.5);
}

TEST_F(VehicleCli, HelpAndUsage) {
  RunResult r = run("vehicle --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("replay"), std::string::npos);
  r = run("vehicle replay --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("t,rudder_deg,stern_deg,rpm"), std::string::npos);
  r = run("vehicle");
  EXPECT_EQ(r.code, 2);
  r = run("vehicle replay");
  EXPECT_EQ(r.code, 2);
  r = run("vehicle replay x.csv --bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--bogus"), std::string::npos);
  r = run("vehicle replay x.csv --rtol 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--rtol: expected a number in [1e-14, 0.01], got 0"), std::string::npos) << r.err;
  r = run("vehicle replay x.csv --initial 1,2,3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--initial"), std::string::npos);
}

TEST_F(VehicleCli, BadRowsExitTwoWithFileAndLine) {
  const struct {
    const char* name;
    const char* text;
    const char* expect;
  } cases[] = {
      {"word.csv", "t,rudder_deg,stern_deg,rpm\n0,0,0,1000\n0.1,abc,0,1000\n", "word.csv:3: column 'rudder_deg'"},
      {"nan.csv", "t,rudder_deg,stern_deg,rpm\n0,0,0,1000\n0.1,0,0,1000\n0.2,0,nan,1000\n", "nan.csv:4: column 'stern_deg'"},
      {"back.csv", "t,rudder_deg,stern_deg,rpm\n0,0,0,1000\n0.2,0,0,1000\n0.1,0,0,1000\n", "back.csv:4: column 't'"},
      {"same.csv", "t,rudder_deg,stern_deg,rpm\n# comment\n0,0,0,1000\n0,0,0,1000\n", "same.csv:4: column 't'"},
      {"cols.csv", "t,rudder_deg,stern_deg,rpm\n0,0,0,1000\n0.1,0,0\n", "cols.csv:3: expected 4 columns"},
      {"header.csv", "t,rudder_rad,stern_deg,rpm\n0,0,0,1000\n", "header.csv: header"},
  };
  for (const auto& c : cases) {
    const std::string path = write(c.name, c.text);
    const RunResult r = run("vehicle replay '" + path + "'");
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name;
  }
  const RunResult missing = run("vehicle replay '" + dir_ + "/nope.csv'");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos);
}

}  // namespace
}  // namespace floe::vehicle
