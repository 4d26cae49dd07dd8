// The open-loop envelope (floe/vehicle/envelope.hpp) on the spec's model, its
// agreement with `floe vehicle replay`, and the `floe vehicle envelope` CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "floe/core/csv.hpp"
#include "floe/vehicle/envelope.hpp"
#include "test_support.hpp"

namespace floe::vehicle {
namespace {

using floe::core::deg_to_rad;
using floe::core::rad_to_deg;

IntegratorOptions tight() {
  IntegratorOptions o;
  o.rtol = o.atol = 1e-8;
  return o;
}

TEST(FirstOrderFit, RecoversTimeConstantAndDeadTime) {
  std::vector<double> t, y;
  for (int k = 0; k <= 400; ++k) {
    const double tk = 0.025 * k;
    t.push_back(tk);
    const double since = tk - 1.0 - 0.2;  // step at 1 s, dead time 0.2 s
    y.push_back(3.0 + (since > 0 ? -2.0 * (1 - std::exp(-since / 0.7)) : 0.0));
  }
  const FirstOrderFit f = fit_first_order(t, y, 1.0, 3.0, 1.0);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.time_constant, 0.7, 1e-9);
  EXPECT_NEAR(f.dead_time, 0.2, 1e-9);
  EXPECT_NEAR(f.rise_63, 0.9, 0.025 + 1e-9);
  EXPECT_GT(f.samples, 20);
  // No change: no fit.
  EXPECT_FALSE(fit_first_order(t, y, 1.0, 3.0, 3.0).valid);
}

TEST(Envelope, SurgeEquilibriumMatchesTheSpecTable) {
  const Remus100 model;
  // Spec §9: 1200 rpm -> 2.0093 m/s, 1525 rpm -> 2.5536 m/s (steady, with the small roll).
  EXPECT_NEAR(speed_for_rpm(model, 1200.0), 2.0093, 0.002 * 2.0093);
  EXPECT_NEAR(speed_for_rpm(model, 1525.0), 2.5536, 0.002 * 2.5536);
  EXPECT_NEAR(rpm_for_speed(model, speed_for_rpm(model, 1000.0)), 1000.0, 1e-6);
  EXPECT_THROW(rpm_for_speed(model, 2.7), std::invalid_argument);
  EXPECT_THROW(rpm_for_speed(model, 0.0), std::invalid_argument);
}

TEST(Envelope, TenDegreeTurnMatchesTheSpec) {
  // Spec §9: at 1200 rpm with +10 deg rudder, r = 0.0767 rad/s at U = 1.99 m/s, v = -0.186 m/s.
  const Remus100 model;
  const TurnPoint p = steady_turn(model, tight(), speed_for_rpm(model, 1200.0), deg_to_rad(10.0), OpenLoopOptions{});
  EXPECT_NEAR(p.rpm, 1200.0, 1e-6);
  EXPECT_NEAR(p.yaw_rate, 0.0767, 0.01 * 0.0767);
  EXPECT_NEAR(p.speed, 1.99, 0.01);
  EXPECT_NEAR(p.sway, -0.186, 0.01);
  EXPECT_NEAR(p.radius, p.speed / p.yaw_rate, 1e-12);
}

TEST(Envelope, FivedegreeSternStepMatchesTheSpec) {
  // Spec §9: at 1200 rpm with +5 deg stern, theta settles near -12.7 deg, diving at about 0.42 m/s.
  const Remus100 model;
  const PitchPoint p = steady_pitch(model, tight(), speed_for_rpm(model, 1200.0), deg_to_rad(5.0), OpenLoopOptions{});
  EXPECT_NEAR(rad_to_deg(p.pitch), -12.7, 0.3);
  EXPECT_NEAR(p.depth_rate, 0.42, 0.02);
  ASSERT_TRUE(p.pitch_fit.valid);
  EXPECT_GT(p.pitch_fit.time_constant, 0.3);
  EXPECT_LT(p.pitch_fit.time_constant, 5.0);
}

// The fin moment grows with U^2, the model's linear yaw damping (M66/T_yaw)
// does not scale with speed: the yaw rate grows faster than U and the
// full-rudder radius U/r shrinks monotonically with speed (23.9 m at 1 m/s,
// 18.6 m at 2.5 m/s).
TEST(Envelope, FullRudderRadiusShrinksMonotonicallyWithSpeed) {
  const Remus100 model;
  OpenLoopOptions o;
  o.speeds = {1.0, 1.5, 2.0, 2.5};
  o.rudders = {deg_to_rad(15.0)};
  o.sterns = {deg_to_rad(5.0)};
  const OpenLoopEnvelope env = open_loop_envelope(model, tight(), o);
  ASSERT_EQ(env.turns.size(), 4u);
  ASSERT_EQ(env.pitch.size(), 8u);
  for (std::size_t i = 0; i < env.turns.size(); ++i) {
    const TurnPoint& p = env.turns[i];
    EXPECT_NEAR(p.straight_speed, o.speeds[i], 0.01 * o.speeds[i]);
    EXPECT_GT(p.yaw_rate, 0.0);  // + rudder turns to starboard
    EXPECT_LT(p.speed, p.straight_speed);  // the turn bleeds speed
    ASSERT_TRUE(p.yaw_rate_fit.valid);
    // Yaw: at most the 1 s of the linear damping (M66 / D66); cross-flow drag
    // only adds damping. The 0.1 s fin lag shows as dead time.
    EXPECT_GT(p.yaw_rate_fit.time_constant, 0.05);
    EXPECT_LT(p.yaw_rate_fit.time_constant, 1.0);
    EXPECT_GT(p.yaw_rate_fit.dead_time, -0.2);
    EXPECT_LT(p.yaw_rate_fit.dead_time, 0.5);
    if (i > 0) {
      EXPECT_LT(p.radius, env.turns[i - 1].radius) << "speed " << o.speeds[i];
      EXPECT_GT(p.yaw_rate, env.turns[i - 1].yaw_rate) << "speed " << o.speeds[i];
    }
  }
  // The number: about 5.8 deg/s at 2 m/s with full rudder.
  EXPECT_NEAR(rad_to_deg(env.turns[2].yaw_rate), 5.8, 0.3);
  // Stern +5 deg dives (theta < 0), -5 deg climbs.
  for (std::size_t i = 0; i < env.pitch.size(); i += 2) {
    EXPECT_LT(env.pitch[i].pitch, 0.0);
    EXPECT_GT(env.pitch[i].depth_rate, 0.0);
    EXPECT_GT(env.pitch[i + 1].pitch, 0.0);
    EXPECT_LT(env.pitch[i + 1].depth_rate, 0.0);
  }
}

TEST(Envelope, RejectsBadOptions) {
  const Remus100 model;
  OpenLoopOptions o;
  o.speeds = {};
  EXPECT_THROW(open_loop_envelope(model, tight(), o), std::invalid_argument);
  o = OpenLoopOptions{};
  o.rudders = {-0.1};
  EXPECT_THROW(open_loop_envelope(model, tight(), o), std::invalid_argument);
  o = OpenLoopOptions{};
  o.steady_window_s = o.response_s;
  EXPECT_THROW(open_loop_envelope(model, tight(), o), std::invalid_argument);
}

// ---- against the real binaries ---------------------------------------------

class EnvelopeCli : public test::FloeCli {};

// The full-rudder point at 2 m/s, re-flown by `floe vehicle replay` from the
// same command table and start state.
TEST_F(EnvelopeCli, FullRudderAtTwoMetresPerSecondMatchesReplay) {
  const Remus100 model;
  const OpenLoopOptions o;
  const double speed = 2.0, rudder = deg_to_rad(15.0);
  const TurnPoint p = steady_turn(model, tight(), speed, rudder, o);
  const double rpm = rpm_for_speed(model, speed);

  std::ofstream inputs(dir_ + "/inputs.csv");
  inputs << "t,rudder_deg,stern_deg,rpm\n";
  inputs.precision(17);
  for (const InputRow& row : step_inputs(rpm, rudder, 0.0, o))
    inputs << row.t << "," << rad_to_deg(row.rudder_rad) << "," << rad_to_deg(row.stern_rad) << "," << row.rpm << "\n";
  inputs.close();
  std::ostringstream cfg;
  cfg.precision(17);
  cfg << "vehicle:\n  initial: {position: [0, 0, " << o.depth << "], velocity: [" << speed
      << ", 0, 0, 0, 0, 0], actuators: {rpm: " << rpm << "}}\n";
  const std::string config = write("vehicle.yaml", cfg.str());
  const test::RunResult r = run("vehicle replay '" + dir_ + "/inputs.csv' --config '" + config + "' --out '" + dir_ +
                                "/states.csv'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto table = floe::core::read_numeric_csv(dir_ + "/states.csv", {"t", "r", "u", "v", "w"});
  const double t_end = table.rows.back()[table.column("t")];
  double sum_r = 0, sum_u = 0;
  int n = 0;
  for (const auto& row : table.rows)
    if (row[table.column("t")] >= t_end - o.steady_window_s - 1e-9) {
      sum_r += row[table.column("r")];
      sum_u += std::hypot(row[table.column("u")], row[table.column("v")], row[table.column("w")]);
      ++n;
    }
  ASSERT_GT(n, 10);
  EXPECT_NEAR(p.yaw_rate, sum_r / n, 0.02 * std::abs(sum_r / n));
  EXPECT_NEAR(p.speed, sum_u / n, 0.02 * (sum_u / n));
}

TEST_F(EnvelopeCli, SmallGridWritesTableAndJson) {
  const std::string out = dir_ + "/env.json";
  const test::RunResult r = run("vehicle envelope --speeds 1.5,2.5 --rudders-deg 15 --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recommended planner bounds"), std::string::npos);
  EXPECT_NE(r.out.find("--set planner.bounds.r_deg=["), std::string::npos);
  const std::string json = test::slurp(out);
  for (const char* key : {"\"open_loop\"", "\"closed_loop\"", "\"turns\"", "\"yaw_rate_fit\"", "\"pitch_rate\"",
                          "\"turn_tracking\"", "\"yoyo\"", "\"recommended_bounds\"", "\"r_deg\"", "\"q_deg\"",
                          "\"theta_deg\"", "\"u_feasible\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
}

TEST_F(EnvelopeCli, BadInputIsOneLineAndExitTwo) {
  const std::string bad_key = write("bad.yaml", "control: {autopilot: {pitch: {kp: -1}}}\n");
  const std::string bad_rate = write("rate.yaml", "control: {rate: 0}\n");
  for (const std::string& args :
       {std::string("--margin 0"), std::string("--margin 1.5"), std::string("--speed 3"), std::string("--speed 2,1"),
        std::string("--speed 1,2,3"), std::string("--speeds 1,x"), std::string("--rudders-deg 20"),
        std::string("--bogus"), std::string("extra"), "--config '" + dir_ + "/missing.yaml'",
        "--config '" + bad_key + "'", "--config '" + bad_rate + "'", std::string("--out /nonexistent-dir/x.json")}) {
    const test::RunResult r = run("vehicle envelope " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    ASSERT_FALSE(r.err.empty()) << args;
    // One line saying what is wrong (the shared argument parser may add a usage line).
    const std::size_t eol = r.err.find('\n');
    EXPECT_EQ(r.err.rfind("floe vehicle: ", 0), 0u) << args << ": " << r.err;
    EXPECT_TRUE(eol == r.err.size() - 1 || r.err.compare(eol + 1, 6, "usage:") == 0) << args << ": " << r.err;
  }
  EXPECT_NE(run("vehicle envelope --config '" + bad_key + "'").err.find("control.autopilot.pitch.kp"), std::string::npos);
  const test::RunResult help = run("vehicle envelope --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--margin"), std::string::npos);
}

}  // namespace
}  // namespace floe::vehicle
