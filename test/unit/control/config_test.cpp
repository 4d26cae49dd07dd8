#include <gtest/gtest.h>

#include <string>

#include "floe/control/config.hpp"
#include "floe/core/angles.hpp"
#include "../config_fixture.hpp"

using floe::control::ControlConfig;
using floe::control::LawnmowerAxis;
using floe::control::ReferenceKind;
using floe::control::ReferenceSource;
using floe::control::TurnDirection;
using floe::core::deg_to_rad;

namespace {

ControlConfig load(const std::string& yaml) {
  return floe::test::load_block<ControlConfig>(yaml, "control", floe::control::load_control_config);
}

std::string error_of(const std::string& yaml) {
  return floe::test::config_error([&] { load(yaml); });
}

}  // namespace

TEST(ControlConfig, EmptyBlockKeepsTheTunedDefaults) {
  const ControlConfig c = load("control: {}");
  const ControlConfig d;
  EXPECT_DOUBLE_EQ(c.guidance.approach_speed_max, 1.0);
  EXPECT_DOUBLE_EQ(c.guidance.delta, 5.0);
  EXPECT_DOUBLE_EQ(c.guidance.kappa_i, 0.003);
  EXPECT_DOUBLE_EQ(c.guidance.pitch_limit, deg_to_rad(15.0));
  EXPECT_DOUBLE_EQ(c.autopilot.pitch.kp, d.autopilot.pitch.kp);
  EXPECT_DOUBLE_EQ(c.autopilot.heading.kd, d.autopilot.heading.kd);
  EXPECT_DOUBLE_EQ(c.autopilot.speed.ki, d.autopilot.speed.ki);
  EXPECT_DOUBLE_EQ(c.autopilot.rpm_max, 1525.0);
  EXPECT_DOUBLE_EQ(c.autopilot.pitch_feedforward, d.autopilot.pitch_feedforward);
  EXPECT_DOUBLE_EQ(c.guidance.integral_zone, 1.0);
  EXPECT_EQ(c.reference.source, ReferenceSource::scripted);
  EXPECT_EQ(c.reference.scripted.kind, ReferenceKind::line);
  // The process keys: 20 Hz, the vehicle state's limit from floe-sim's 20 Hz, the failsafe's defaults.
  EXPECT_DOUBLE_EQ(c.rate, 20.0);
  EXPECT_DOUBLE_EQ(c.state_max_age, 0.55);
  EXPECT_DOUBLE_EQ(c.failsafe.reference_max_age, 0.7);
  EXPECT_DOUBLE_EQ(c.failsafe.ice_max_age, 3.0);
  EXPECT_DOUBLE_EQ(c.failsafe.startup_grace, 30.0);
  EXPECT_DOUBLE_EQ(c.failsafe.settings.loiter_radius, d.failsafe.settings.loiter_radius);
}

TEST(ControlConfig, ReadsTheProcessKeysAndTheFailsafeBlock) {
  const ControlConfig c = load(
      "control: {rate: 10, state_max_age: 1.5, failsafe: {reference_max_age: 2, startup_grace: 5, loiter_radius: 60}}");
  EXPECT_DOUBLE_EQ(c.rate, 10.0);
  EXPECT_DOUBLE_EQ(c.state_max_age, 1.5);
  EXPECT_DOUBLE_EQ(c.failsafe.reference_max_age, 2.0);
  EXPECT_DOUBLE_EQ(c.failsafe.startup_grace, 5.0);
  EXPECT_DOUBLE_EQ(c.failsafe.settings.loiter_radius, 60.0);
  EXPECT_EQ(error_of("control: {rate: 0}"), "run.yaml: control.rate: expected a number > 0, got '0'");
  EXPECT_EQ(error_of("control: {state_max_age: 0}"),
            "run.yaml: control.state_max_age: expected a number in [0.01, 3600], got '0'");
  EXPECT_EQ(error_of("control: {failsafe: {handback_time: 0}}"),
            "run.yaml: control.failsafe.handback_time: expected a number in [0.1, 600], got '0'");
  EXPECT_EQ(error_of("control: {failsafe: {speeds: 1}}"),
            "run.yaml: control.failsafe.speeds: expected a known key here, got an unknown key");
}

TEST(ControlConfig, ReadsTheBriefExample) {
  const ControlConfig c = load(R"(
control:
  guidance: {approach_speed_max: 0.8, delta: 4.0, kappa_i: 0.002, pitch_limit_deg: 12, integral_limit_deg: 3,
             integral_zone: 2.5, min_horizontal_speed: 0.01}
  autopilot:
    speed: {kp: 500, ki: 100, kd: 0, integral_limit: 300}
    pitch: {kp: 1.5, ki: 0.2, kd: 0.9, integral_limit_deg: 8, derivative_filter_tau: 0.05}
    heading: {kp: 1.2}
    fin_limit_deg: 12
    rpm_max: 1400
    speed_feedforward: 590
    pitch_feedforward: 0
    feedforward_speed_min: 1.5
  reference: {source: scripted, scripted: {kind: line, start: [20, 20, 12], heading_deg: 45, speed: 2.0}}
)");
  EXPECT_DOUBLE_EQ(c.guidance.approach_speed_max, 0.8);
  EXPECT_DOUBLE_EQ(c.guidance.delta, 4.0);
  EXPECT_DOUBLE_EQ(c.guidance.kappa_i, 0.002);
  EXPECT_NEAR(c.guidance.pitch_limit, deg_to_rad(12.0), 1e-15);
  EXPECT_NEAR(c.guidance.integral_limit, deg_to_rad(3.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.guidance.integral_zone, 2.5);
  EXPECT_DOUBLE_EQ(c.guidance.min_horizontal_speed, 0.01);
  EXPECT_DOUBLE_EQ(c.autopilot.pitch_feedforward, 0.0);
  EXPECT_DOUBLE_EQ(c.autopilot.feedforward_speed_min, 1.5);
  EXPECT_DOUBLE_EQ(c.autopilot.speed.kp, 500);
  EXPECT_DOUBLE_EQ(c.autopilot.speed.integral_limit, 300);
  EXPECT_DOUBLE_EQ(c.autopilot.pitch.kd, 0.9);
  EXPECT_NEAR(c.autopilot.pitch.integral_limit, deg_to_rad(8.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.autopilot.pitch.derivative_filter_tau, 0.05);
  EXPECT_DOUBLE_EQ(c.autopilot.heading.kp, 1.2);
  EXPECT_DOUBLE_EQ(c.autopilot.heading.ki, floe::control::AutopilotGains::default_heading_gains().ki);
  EXPECT_NEAR(c.autopilot.fin_limit, deg_to_rad(12.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.autopilot.rpm_max, 1400);
  EXPECT_DOUBLE_EQ(c.autopilot.speed_feedforward, 590);
  EXPECT_EQ(c.reference.scripted.start, Eigen::Vector3d(20, 20, 12));
  EXPECT_NEAR(c.reference.scripted.heading, deg_to_rad(45.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.reference.scripted.speed, 2.0);
}

TEST(ControlConfig, ReadsEveryReferenceKind) {
  ControlConfig c = load(
      "control: {reference: {scripted: {kind: turn, radius: 80, direction: port, centre: [100, 50], depth: 9, "
      "start_bearing_deg: 90, speed: 1.5, start_time: 3}}}");
  EXPECT_EQ(c.reference.scripted.kind, ReferenceKind::turn);
  EXPECT_EQ(c.reference.scripted.direction, TurnDirection::port);
  EXPECT_NEAR((c.reference.scripted.start - Eigen::Vector3d(100, 130, 9)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.reference.scripted.heading, 0.0, 1e-12);  // port at bearing 90°: heading north
  EXPECT_DOUBLE_EQ(c.reference.scripted.start_time, 3.0);

  c = load("control: {reference: {scripted: {kind: dive, pitch_deg: -10, depth_min: 5, depth_max: 25, yoyo: true}}}");
  EXPECT_NEAR(c.reference.scripted.pitch, deg_to_rad(-10.0), 1e-15);
  EXPECT_TRUE(c.reference.scripted.yoyo);
  EXPECT_DOUBLE_EQ(c.reference.scripted.depth_max, 25.0);

  c = load(
      "control: {reference: {scripted: {kind: lawnmower, box_min: [0, 0], box_max: [200, 100], spacing: 25, "
      "legs: 3, along: east, depth: 14}}}");
  EXPECT_EQ(c.reference.scripted.along, LawnmowerAxis::east);
  EXPECT_EQ(c.reference.scripted.legs, 3);
  EXPECT_DOUBLE_EQ(c.reference.scripted.depth, 14.0);

  c = load("control: {reference: {source: planner}}");
  EXPECT_EQ(c.reference.source, ReferenceSource::planner);
}

TEST(ControlConfig, ErrorsAreOneLineWithTheKeyPath) {
  EXPECT_EQ(error_of("control: {guidance: {delta: -1}}"),
            "run.yaml: control.guidance.delta: expected a number in [0.001, 1000], got '-1'");
  EXPECT_EQ(error_of("control: {guidance: {Delta: 5}}"),
            "run.yaml: control.guidance.Delta: expected a known key here, got an unknown key");
  EXPECT_EQ(error_of("control: {autopilot: {pitch: {kp: fast}}}"),
            "run.yaml: control.autopilot.pitch.kp: expected a number >= 0, got 'fast'");
  EXPECT_EQ(error_of("control: {autopilot: {speed: {integral_limit_deg: 3}}}"),
            "run.yaml: control.autopilot.speed.integral_limit_deg: expected a known key here, got an unknown key");
  EXPECT_EQ(error_of("control: {autopilot: {rpm_max: 2000}}"),
            "run.yaml: control.autopilot.rpm_max: expected a number in [1, 1525], got '2000'");
  EXPECT_EQ(error_of("control: {reference: {source: joystick}}"),
            "run.yaml: control.reference.source: expected one of scripted, planner, got 'joystick'");
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: spiral}}}"),
            "run.yaml: control.reference.scripted.kind: expected one of line, turn, dive, lawnmower, got 'spiral'");
  // A key of another kind is unknown here.
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: line, radius: 50}}}"),
            "run.yaml: control.reference.scripted.radius: expected a known key here, got an unknown key");
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: turn, centre: [0, 0], start: [1, 2, 3]}}}"),
            "run.yaml: control.reference.scripted.start: expected either start/heading_deg or "
            "centre/depth/start_bearing_deg, got both");
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: dive, depth_max: 10}}}"),
            "run.yaml: control.reference.scripted.start: expected a start depth within [depth_min, depth_max], got z = "
            "12.000000");
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: lawnmower, legs: 40}}}"),
            "run.yaml: control.reference.scripted.kind: expected a consistent scripted reference, got scripted "
            "reference: lawnmower: 40 legs do not fit in the box (at most 7)");
  EXPECT_EQ(error_of("control: {reference: {scripted: {kind: line, start: [1, 2]}}}"),
            "run.yaml: control.reference.scripted.start: expected a sequence of 3 finite numbers, got a sequence of 2");
  EXPECT_EQ(error_of("control: {pid: {}}"), "run.yaml: control.pid: expected a known key here, got an unknown key");
}
