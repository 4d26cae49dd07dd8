// Closed loop in-process: scripted reference → CB guidance → autopilot →
// REMUS-100 (CVODE), 20 Hz with a zero-order hold on the commands, from the
// case-study start [20, 20, 12] m, heading 45°. The measured numbers are
// printed and recorded as test properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "closed_loop.hpp"

using floe::control::ReferenceKind;
using floe::control::TurnDirection;
using floe::control::testing::ClosedLoopMetrics;
using floe::control::testing::ClosedLoopSetup;
using floe::control::testing::evaluate;
using floe::control::testing::run_closed_loop;
using floe::core::deg_to_rad;
using floe::core::rad_to_deg;

namespace {

void report(const std::string& name, const ClosedLoopMetrics& m) {
  std::cout << "[closed loop] " << name << ": rms 3-D error " << m.rms_position_error << " m, max "
            << m.max_position_error << " m, rms depth error " << m.rms_depth_error << " m, max depth error "
            << m.max_depth_error << " m, stern sign changes " << m.stern_sign_changes_per_min
            << "/min, stern reversals " << m.stern_reversals_per_min << "/min, rudder reversals "
            << m.rudder_reversals_per_min << "/min, max fin " << rad_to_deg(m.max_fin) << " deg\n";
  ::testing::Test::RecordProperty(name + "_rms_position_error_m", std::to_string(m.rms_position_error));
  ::testing::Test::RecordProperty(name + "_max_position_error_m", std::to_string(m.max_position_error));
  ::testing::Test::RecordProperty(name + "_rms_depth_error_m", std::to_string(m.rms_depth_error));
  ::testing::Test::RecordProperty(name + "_stern_sign_changes_per_min", std::to_string(m.stern_sign_changes_per_min));
  ::testing::Test::RecordProperty(name + "_stern_reversals_per_min", std::to_string(m.stern_reversals_per_min));
}

ClosedLoopSetup case_start(ReferenceKind kind, double initial_speed) {
  ClosedLoopSetup s;  // start [20, 20, 12], heading 45°, 20 Hz, default gains
  s.reference.kind = kind;
  s.reference.start = s.start;
  s.reference.heading = s.heading;
  s.reference.speed = 2.0;
  s.initial_speed = initial_speed;
  return s;
}

}  // namespace

TEST(ClosedLoop, StraightLineFromRest) {
  ClosedLoopSetup s = case_start(ReferenceKind::line, 0.0);
  s.duration = 240;
  const auto log = run_closed_loop(s);
  const ClosedLoopMetrics m = evaluate(log, 60.0);
  report("line_from_rest", m);
  EXPECT_LE(m.rms_position_error, 1.0);
  EXPECT_LE(m.rms_depth_error, 0.5);
  // The start is demanding (the reference leaves at 2 m/s, the vehicle is at
  // rest): the vehicle falls behind and catches up with the propeller limit.
  const ClosedLoopMetrics transient = evaluate(log, 0.0);
  std::cout << "[closed loop] line_from_rest: largest error during the start " << transient.max_position_error
            << " m\n";
  EXPECT_LT(transient.max_position_error, 15.0);
}

TEST(ClosedLoop, StraightLineAtCruise) {
  ClosedLoopSetup s = case_start(ReferenceKind::line, 2.0);
  s.duration = 180;
  const ClosedLoopMetrics m = evaluate(run_closed_loop(s), 30.0);
  report("line_at_2mps", m);
  EXPECT_LE(m.rms_position_error, 1.0);
  EXPECT_LE(m.rms_depth_error, 0.5);
}

TEST(ClosedLoop, HoldsDepthAfterADepthStep) {
  ClosedLoopSetup s = case_start(ReferenceKind::line, 2.0);
  s.start.z() = 9.0;  // 3 m above the 12 m reference
  s.duration = 180;
  const auto log = run_closed_loop(s);
  double overshoot = 0;
  for (const auto& e : log) overshoot = std::max(overshoot, e.state.eta(2) - e.reference.position.z());
  const ClosedLoopMetrics m = evaluate(log, 60.0);
  report("depth_hold", m);
  std::cout << "[closed loop] depth_hold: overshoot below the reference after a 3 m step " << overshoot << " m\n";
  EXPECT_LE(m.rms_depth_error, 0.5);
  EXPECT_LE(m.max_depth_error, 0.5);
  EXPECT_LT(overshoot, 0.25);  // 0.07 m with the integral zone; 0.33 m without it
}

TEST(ClosedLoop, TurnOfRadius100) {
  for (const TurnDirection dir : {TurnDirection::starboard, TurnDirection::port}) {
    ClosedLoopSetup s = case_start(ReferenceKind::turn, 2.0);
    s.reference.radius = 100.0;
    s.reference.direction = dir;
    s.duration = 420;  // more than a full circle (314 s)
    const ClosedLoopMetrics m = evaluate(run_closed_loop(s), 60.0);
    report(dir == TurnDirection::starboard ? "turn_r100_starboard" : "turn_r100_port", m);
    EXPECT_LE(m.rms_position_error, 3.0);
    EXPECT_LE(m.rms_depth_error, 0.5);
  }
}

TEST(ClosedLoop, DiveAtTenDegreesWithoutChattering) {
  ClosedLoopSetup s = case_start(ReferenceKind::dive, 2.0);
  s.reference.pitch = deg_to_rad(-10.0);
  s.reference.depth_max = 28.0;  // 16 m at 0.347 m/s: 46 s of dive, then level
  s.duration = 120;
  const auto log = run_closed_loop(s);
  // The dive proper: after the entry transient, before the level-off.
  double sum_gamma = 0, sum_theta = 0;
  int n = 0;
  std::vector<floe::control::testing::ClosedLoopSample> diving;
  for (const auto& e : log)
    if (e.t >= 15.0 && e.t <= 45.0) {
      diving.push_back(e);
      // Flight-path angle of the vehicle from its NED velocity, + up.
      const double c = std::cos(e.state.eta(4)), sn = std::sin(e.state.eta(4));
      const double zdot = -sn * e.state.nu(0) + c * e.state.nu(2);  // φ ≈ 0
      sum_gamma += -std::asin(zdot / e.state.nu.head<3>().norm());
      sum_theta += e.state.eta(4);
      ++n;
    }
  const ClosedLoopMetrics m = evaluate(diving, 0.0);
  report("dive_10deg", m);
  const double gamma = sum_gamma / n, theta = sum_theta / n;
  std::cout << "[closed loop] dive_10deg: mean flight-path angle " << rad_to_deg(gamma) << " deg, mean pitch "
            << rad_to_deg(theta) << " deg\n";
  EXPECT_LE(m.rms_position_error, 1.0);
  EXPECT_NEAR(rad_to_deg(gamma), -10.0, 0.5);
  EXPECT_LE(m.stern_sign_changes_per_min, 2.0);
  EXPECT_LE(m.stern_reversals_per_min, 6.0);
  // Whole run including the level-off at 28 m.
  const ClosedLoopMetrics all = evaluate(log, 15.0);
  report("dive_10deg_with_leveloff", all);
  EXPECT_LE(all.stern_reversals_per_min, 10.0);
  EXPECT_LE(all.rms_position_error, 1.5);
}

TEST(ClosedLoop, YoyoBetween8And25m) {
  ClosedLoopSetup s = case_start(ReferenceKind::dive, 2.0);
  s.reference.pitch = deg_to_rad(-10.0);
  s.reference.depth_min = 8.0;
  s.reference.depth_max = 25.0;
  s.reference.yoyo = true;
  s.duration = 300;
  const ClosedLoopMetrics m = evaluate(run_closed_loop(s), 30.0);
  report("yoyo_10deg", m);
  EXPECT_LE(m.rms_position_error, 1.5);
  EXPECT_LE(m.stern_reversals_per_min, 10.0);
}

TEST(ClosedLoop, LawnmowerWithFeasibleTurns) {
  // Three 250 m legs 50 m apart (turn radius 25 m), entered on the first leg at 2 m/s.
  ClosedLoopSetup s;
  s.reference.kind = ReferenceKind::lawnmower;
  s.reference.box_min = Eigen::Vector2d(0, 0);
  s.reference.box_max = Eigen::Vector2d(300, 300);
  s.reference.spacing = 50.0;
  s.reference.legs = 3;
  s.reference.depth = 12.0;
  s.start = Eigen::Vector3d(25, 0, 12);
  s.heading = 0.0;
  s.initial_speed = 2.0;
  const floe::control::ScriptedReference ref(s.reference);
  s.duration = ref.path_length() / 2.0;  // to the end of the last leg
  const ClosedLoopMetrics m = evaluate(run_closed_loop(s), 0.0);
  report("lawnmower_spacing50", m);
  EXPECT_LE(m.rms_position_error, 1.5);
  EXPECT_LE(m.max_position_error, 4.0);
  EXPECT_LE(m.rms_depth_error, 0.5);
}

// ---- planner-shaped references at the planners' bounds -----------------------
// The reference floe-stp publishes: the planner model (planning/model.hpp)
// flown at 5 Hz with inputs nu = [u, q, r] held over each 0.2 s step, and
// between two references the controller's advance() along the arc, as
// floe-control does. The planner state is the reference itself (p, and
// theta, psi from v); `inputs(t, ref)` gives the input of the step from t.
namespace {

using PlannerInputs = std::function<Eigen::Vector3d(double t, const floe::control::Reference& state)>;

double pitch_of(const floe::control::Reference& r) { return std::atan2(-r.velocity.z(), r.velocity.head<2>().norm()); }

std::vector<floe::control::testing::ClosedLoopSample> run_planner_shaped(const PlannerInputs& inputs,
                                                                         double duration,
                                                                         const floe::control::GuidanceParams& guidance = {}) {
  floe::control::Reference ref;
  ref.position = Eigen::Vector3d(20.0, 20.0, 12.0);
  ref.velocity = 2.0 * Eigen::Vector3d(std::cos(deg_to_rad(45.0)), std::sin(deg_to_rad(45.0)), 0.0);
  floe::vehicle::VehicleState x0 = floe::vehicle::VehicleState::Zero();
  x0.head<3>() = ref.position;
  x0(floe::vehicle::kPsi) = deg_to_rad(45.0);
  x0(floe::vehicle::kU) = 2.0;
  x0(floe::vehicle::kRpm) = 2.0 * floe::control::AutopilotGains{}.speed_feedforward;
  const double stp_dt = 0.2;
  double t_ref = 0.0;
  bool first = true;
  return floe::control::testing::run_reference_loop(
      x0,
      [&](double t, const floe::core::MotionState&) {
        if (first || t >= t_ref + stp_dt - 1e-9) {
          if (!first) ref = floe::control::advance(ref, t - t_ref);  // the arc flown since the last cycle
          const Eigen::Vector3d nu = inputs(t, ref);
          ref.velocity *= nu[0] / ref.velocity.norm();
          ref.pitch_rate = nu[1];
          ref.yaw_rate = nu[2];
          t_ref = t;
          first = false;
        }
        return floe::control::advance(ref, t - t_ref);
      },
      duration, 20.0, guidance);
}

}  // namespace

// The yaw-rate bound from the envelope (floe vehicle envelope: 5.79 deg/s with
// full rudder at 2 m/s, recommended 4.74 deg/s) in a plan shaped as the STP
// shapes it: straight, a starboard turn at the bound, straight, a port turn at
// the bound, the yaw rate moving toward each new value as the STP's input-rate
// penalty moves it (a first-order lag of about S/Gamma T_stp = 1 s). With the
// guidance retuned for these bounds (delta 2 m, approach speed 1.5 m/s) it is
// tracked within 1 m RMS once settled (the paper's guidance, delta 5 m and 1
// m/s, lags 1.7 m RMS); at Table 1's 8.6 deg/s the vehicle cannot follow the
// same plan.
TEST(ClosedLoop, PlannerShapedTurnsAtTheYawRateBound) {
  const auto plan = [](double r_bound) {
    auto r = std::make_shared<double>(0.0);
    return [r_bound, r](double t, const floe::control::Reference&) {
      const double target = t < 20 ? 0.0 : t < 96 ? r_bound : t < 116 ? 0.0 : t < 192 ? -r_bound : 0.0;
      *r += (target - *r) * (0.2 / 1.0);
      return Eigen::Vector3d(2.0, 0.0, *r);
    };
  };
  floe::control::GuidanceParams retuned;
  retuned.delta = 2.0;
  retuned.approach_speed_max = 1.5;
  const ClosedLoopMetrics m = evaluate(run_planner_shaped(plan(deg_to_rad(4.74)), 220.0, retuned), 30.0);
  report("planner_turns_4.74dps", m);
  EXPECT_LE(m.rms_position_error, 1.0);   // 0.50 m measured
  EXPECT_LE(m.max_position_error, 1.25);  // 1.08 m, entering the turns (the rudder meets its limit there)
  const ClosedLoopMetrics paper = evaluate(run_planner_shaped(plan(deg_to_rad(4.74)), 220.0), 30.0);
  report("planner_turns_4.74dps_paper_guidance", paper);
  EXPECT_GT(paper.max_position_error, 1.0);
  const ClosedLoopMetrics table1 = evaluate(run_planner_shaped(plan(deg_to_rad(8.6)), 220.0, retuned), 30.0);
  report("planner_turns_8.6dps", table1);
  EXPECT_GT(table1.max_position_error, 5.0);
}

// A planner-shaped yo-yo between 8 and 25 m at the pitch bound (+-15 deg,
// entered and left at the pitch-rate bound 8.6 deg/s), the paper's guidance:
// tracked, and the stern plane changes sign about once per leg, not at every
// reference (1.6 per minute measured). At a pitch bound equal to the
// guidance's pitch limit the vehicle, flying a smaller path angle than its
// pitch, lags in depth (0.73 m RMS, 1.04 m max): a planner pitch bound below
// the guidance limit would leave it room to catch up.
TEST(ClosedLoop, PlannerShapedYoyoAtThePitchBoundWithoutChatter) {
  const double theta_max = deg_to_rad(15.0), q_max = deg_to_rad(8.6), dt = 0.2;
  bool down = true;
  const auto inputs = [&](double, const floe::control::Reference& state) {
    if (down && state.position.z() >= 25.0) down = false;
    if (!down && state.position.z() <= 8.0) down = true;
    const double target = down ? -theta_max : theta_max;
    const double q = std::clamp((target - pitch_of(state)) / dt, -q_max, q_max);
    return Eigen::Vector3d(2.0, q, 0.0);
  };
  const auto log = run_planner_shaped(inputs, 300.0);
  const ClosedLoopMetrics m = evaluate(log, 30.0);
  report("planner_yoyo_15deg", m);
  EXPECT_LE(m.rms_position_error, 1.0);
  EXPECT_LE(m.max_position_error, 1.5);
  EXPECT_LE(m.stern_sign_changes_per_min, 6.0);
}

