// UnderIceFailsafe, HandBack and FailsafeSupervisor without the vehicle
// (the closed loop is failsafe_loop_test.cpp), and the failsafe config block.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "floe/control/config.hpp"
#include "floe/control/failsafe.hpp"

using floe::control::FailsafeConfig;
using floe::control::FailsafeSettings;
using floe::control::FailsafeSupervisor;
using floe::control::HandBack;
using floe::control::Reference;
using floe::control::UnderIceFailsafe;
using floe::core::deg_to_rad;
using floe::core::MotionState;

namespace {

MotionState at(double x, double y, double z, double heading_deg, double u = 2.0) {
  MotionState s;
  s.eta << x, y, z, 0.0, 0.0, deg_to_rad(heading_deg);
  s.nu(0) = u;
  return s;
}

UnderIceFailsafe paper_failsafe(const FailsafeSettings& settings = {}) {
  return UnderIceFailsafe(settings, floe::world::MissionBox{}, floe::world::paper_ridges());
}

}  // namespace

TEST(FailsafeDepth, KnownIceKeepsTheDepthWithinTheBand) {
  UnderIceFailsafe f = paper_failsafe();
  // Draft 3 m: band [3 + 5 + 1, 30 − 2] = [9, 28].
  EXPECT_DOUBLE_EQ(f.top_depth(3.0), 9.0);
  EXPECT_DOUBLE_EQ(f.bottom_depth(), 28.0);
  f.engage(0.0, at(150, 150, 12, 0), 3.0);
  EXPECT_DOUBLE_EQ(f.target_depth(), 12.0);  // already safe: level off where it is
  f.engage(0.0, at(150, 150, 6, 0), 3.0);
  EXPECT_DOUBLE_EQ(f.target_depth(), 9.0);   // too close to the ice: down to the margin
  f.engage(0.0, at(150, 150, 29.5, 0), 3.0);
  EXPECT_DOUBLE_EQ(f.target_depth(), 28.0);  // below the floor margin: up to it
}

TEST(FailsafeDepth, UnknownIceGoesToTheDeepestSafeDepth) {
  UnderIceFailsafe f = paper_failsafe();
  f.engage(0.0, at(150, 150, 10, 0), std::nullopt);
  EXPECT_FALSE(f.ice_known());
  EXPECT_DOUBLE_EQ(f.target_depth(), 28.0);
}

TEST(FailsafeDepth, TheTargetOnlyMovesDeeperAndTracksTheDeepestDraft) {
  UnderIceFailsafe f = paper_failsafe();
  const MotionState s = at(150, 150, 9.5, 0);
  f.engage(0.0, s, 3.0);
  EXPECT_DOUBLE_EQ(f.target_depth(), 9.5);
  f.update(1.0, s, 6.0);  // a deeper keel: 6 + 6 = 12 m
  EXPECT_DOUBLE_EQ(f.target_depth(), 12.0);
  f.update(2.0, s, 1.0);  // thinner ice again: no climb toward ice already seen
  EXPECT_DOUBLE_EQ(f.target_depth(), 12.0);
  f.update(3.0, s, std::nullopt);  // the draft unknown: the deepest safe depth
  EXPECT_DOUBLE_EQ(f.target_depth(), 28.0);
  f.update(4.0, s, 1.0);
  EXPECT_DOUBLE_EQ(f.target_depth(), 28.0);
}

TEST(FailsafeDepth, AnEmptyBandKeepsTheFloorMargin) {
  UnderIceFailsafe f = paper_failsafe();
  f.engage(0.0, at(150, 150, 10, 0), 25.0);  // 25 + 6 = 31 m > 28 m
  EXPECT_DOUBLE_EQ(f.target_depth(), 28.0);
}

TEST(FailsafeDepth, TheReferenceDepthRampsAtTheVerticalSpeed) {
  UnderIceFailsafe f = paper_failsafe();
  const MotionState s = at(150, 150, 10, 0);
  f.engage(0.0, s, std::nullopt);  // target 28 m
  double z = 10.0;
  for (int k = 1; k <= 100; ++k) {
    const Reference r = f.update(0.05 * k, s, std::nullopt);
    EXPECT_NEAR(r.position.z() - z, 0.3 * 0.05, 1e-12);
    EXPECT_NEAR(r.velocity.z(), 0.3, 1e-9);
    z = r.position.z();
  }
}

TEST(FailsafeReference, IsAnchoredAtTheVehicleAtTheFailsafeSpeed) {
  UnderIceFailsafe f = paper_failsafe();
  for (double heading : {0.0, 45.0, 170.0, -100.0}) {
    const MotionState s = at(60, 240, 12, heading);
    f.disengage();
    const Reference r = f.update(0.0, s, 3.0);
    EXPECT_DOUBLE_EQ(r.position.x(), 60.0);
    EXPECT_DOUBLE_EQ(r.position.y(), 240.0);
    EXPECT_NEAR(r.velocity.head<2>().norm(), 1.5, 1e-12);
    const double psi_c = std::atan2(r.velocity.y(), r.velocity.x());
    EXPECT_LE(std::abs(floe::core::wrap_pi(psi_c - deg_to_rad(heading))), deg_to_rad(6.0) + 1e-12);
  }
}

TEST(FailsafeCircle, ChoosesASafeCircleAndPrefersTheTangentOne) {
  UnderIceFailsafe f = paper_failsafe();
  const MotionState s = at(20, 20, 12, 45);  // the case-study start: open water to the right
  f.engage(0.0, s, 3.0);
  EXPECT_TRUE(f.circle_safe());
  EXPECT_GE(f.circle_score(f.centre(), 11, 13, 0.0), 0.0);
  // The tangent circles would cross the box's faces, so the centre is at
  // least R + box_margin = 50 m from every face.
  EXPECT_GE(f.centre().minCoeff(), 50.0 - 1e-9);

  const MotionState open = at(250, 60, 12, 0);  // east of ridge 0, heading north
  f.engage(0.0, open, 3.0);
  EXPECT_TRUE(f.circle_safe());
  EXPECT_EQ(f.direction(), UnderIceFailsafe::Direction::starboard);
  EXPECT_NEAR((f.centre() - Eigen::Vector2d(250, 100)).norm(), 0.0, 1e-9);  // the starboard tangent circle
  // Between the ridges (85 m apart at x = 150) no 40 m circle with 10 m
  // margins fits: one elsewhere, clear of both, is chosen.
  f.engage(0.0, at(150, 150, 12, 0), 3.0);
  EXPECT_TRUE(f.circle_safe());
  EXPECT_GE(f.circle_score(f.centre(), 11, 13, 0.0), 0.0);
  EXPECT_GE((f.centre() - Eigen::Vector2d(150, 150)).norm(), 40.0);
}

TEST(FailsafeCircle, AvoidsTheRidgesAtTheDepthsItWillFly) {
  UnderIceFailsafe f = paper_failsafe();
  // Ridge 0 spans y ∈ [92.5, 107.5] near the surface; 30 m south of it, heading east.
  const MotionState s = at(100, 64, 8, 90);
  f.engage(0.0, s, 3.0);
  ASSERT_TRUE(f.circle_safe());
  const auto ridges = floe::world::paper_ridges();
  for (int i = 0; i < 72; ++i)
    for (const double radius : {10.0, 20.0, 40.0}) {  // the whole disk
      const double a = 2 * floe::core::kPi * i / 72;
      const Eigen::Vector3d q(f.centre().x() + radius * std::cos(a), f.centre().y() + radius * std::sin(a), 8.0);
      for (const auto& r : ridges) EXPECT_GT(r.distance(q), 10.0 - 1e-6);
    }
  // Joining from outside: the vehicle is on (a tangent circle) or outside the
  // chosen circle, so an overshoot falls inside the clear disk.
  EXPECT_GE((s.eta.head<2>() - f.centre()).norm(), 40.0 - 1e-9);
}

TEST(FailsafeCircle, ADriftingRidgeMakesItChooseAgain) {
  auto ridges = floe::world::paper_ridges();
  ridges[0].drift = Eigen::Vector2d(0.0, 1.0);  // 1 m/s toward the circle between the ridges
  UnderIceFailsafe f(FailsafeSettings{}, floe::world::MissionBox{}, ridges);
  const MotionState s = at(150, 150, 12, 0);
  f.engage(0.0, s, 3.0);
  const Eigen::Vector2d first = f.centre();
  for (int k = 1; k <= 1200 && f.circle_changes() == 0; ++k) f.update(0.05 * k, s, 3.0);
  EXPECT_GE(f.circle_changes(), 1);
  EXPECT_NE(f.centre(), first);
}

TEST(FailsafeSettingsCheck, RejectsOutOfRangeSettings) {
  FailsafeSettings s;
  s.speed = 0.0;
  EXPECT_THROW(paper_failsafe(s), std::invalid_argument);
  s = {};
  s.max_heading_error = deg_to_rad(95.0);
  EXPECT_THROW(paper_failsafe(s), std::invalid_argument);
  floe::world::MissionBox flat;
  flat.max.z() = flat.min.z();
  EXPECT_THROW(UnderIceFailsafe(FailsafeSettings{}, flat, {}), std::invalid_argument);
  auto ridges = floe::world::paper_ridges();
  ridges[1].semi_axes.y() = 0.0;
  EXPECT_THROW(UnderIceFailsafe(FailsafeSettings{}, floe::world::MissionBox{}, ridges), std::invalid_argument);
  UnderIceFailsafe f = paper_failsafe();
  MotionState bad = at(1, 1, 1, 0);
  bad.eta(2) = std::nan("");
  EXPECT_THROW(f.update(0.0, bad, 3.0), std::invalid_argument);
}

TEST(HandBackBlend, IsSmoothAndEndsOnThePlanner) {
  HandBack h(10.0);
  h.start(100.0);
  EXPECT_DOUBLE_EQ(h.weight(100.0), 0.0);
  EXPECT_DOUBLE_EQ(h.weight(110.0), 1.0);
  EXPECT_DOUBLE_EQ(h.weight(105.0), 0.5);
  double max_slope = 0.0, prev = 0.0;
  for (int k = 1; k <= 400; ++k) {
    const double w = h.weight(100.0 + 0.05 * k);
    EXPECT_GE(w, prev);
    max_slope = std::max(max_slope, (w - prev) / 0.05);
    prev = w;
  }
  EXPECT_LE(max_slope, 1.5 / 10.0 + 1e-9);
  Reference a, b;
  a.position << 0, 0, 10;
  b.position << 6, 8, 10;
  b.velocity << 2, 0, 0;
  EXPECT_EQ(h.blend(100.0, a, b).position, a.position);
  EXPECT_EQ(h.blend(110.0, a, b).position, b.position);
  EXPECT_EQ(h.blend(110.0, a, b).velocity, b.velocity);
  EXPECT_THROW(HandBack(0.0), std::invalid_argument);
}

TEST(Supervisor, WaitsThenTracksThePlannerWithTheBoundedExtrapolation) {
  FailsafeSupervisor sup(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  const MotionState s = at(150, 150, 12, 0);
  auto out = sup.update(0.0, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::waiting);
  EXPECT_FALSE(out.reference);
  Reference r;
  r.position << 150, 151, 12;
  r.velocity << 0, 2, 0;
  ASSERT_TRUE(sup.planner_reference(0.2, r));
  out = sup.update(0.45, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::planner);
  ASSERT_TRUE(out.reference);
  // floe-control's extrapolation, exactly: p̌ + v̌ (t − stamp).
  EXPECT_EQ(out.reference->position.y(), 151.0 + 2.0 * (0.45 - 0.2));
  EXPECT_EQ(out.reference->velocity, r.velocity);
  ASSERT_EQ(out.events.size(), 1u);
}

TEST(Supervisor, EngagesWhenStaleAndHandsBackOverTheBlendTime) {
  FailsafeConfig cfg;
  FailsafeSupervisor sup(cfg, floe::world::MissionBox{}, floe::world::paper_ridges());
  const MotionState s = at(150, 150, 12, 0);
  Reference r;
  r.position << 150, 150, 12;
  r.velocity << 2, 0, 0;
  sup.planner_reference(0.0, r);
  EXPECT_EQ(sup.update(0.7, s).mode, FailsafeSupervisor::Mode::planner);  // at the limit: still fresh
  auto out = sup.update(0.75, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::failsafe);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].text, "failsafe engaged: planner reference stale since 0.70 s");
  EXPECT_EQ(sup.engagements(), 1);
  for (int k = 16; k <= 400; ++k) EXPECT_EQ(sup.update(0.05 * k, s).mode, FailsafeSupervisor::Mode::failsafe);
  sup.planner_reference(20.0, r);
  out = sup.update(20.05, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::handback);
  // The reference keeps coming (5 Hz) through the blend.
  double t = 20.05;
  for (; t < 30.0; t += 0.05) {
    sup.planner_reference(t, r);
    ASSERT_NE(sup.update(t, s).mode, FailsafeSupervisor::Mode::failsafe);
  }
  sup.planner_reference(30.1, r);
  out = sup.update(30.1, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::planner);
  EXPECT_NEAR(sup.time_in_failsafe(), 30.1 - 0.75, 0.06);
}

TEST(Supervisor, NoReferenceAfterTheGraceIsAFault) {
  FailsafeConfig cfg;
  cfg.startup_grace = 5.0;
  FailsafeSupervisor sup(cfg, floe::world::MissionBox{}, floe::world::paper_ridges());
  const MotionState s = at(150, 150, 12, 0);
  EXPECT_EQ(sup.update(5.0, s).mode, FailsafeSupervisor::Mode::waiting);
  const auto out = sup.update(5.05, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::failsafe);
  EXPECT_TRUE(out.reference);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].text, "failsafe engaged: no planner reference by 5.00 s");
}

TEST(Supervisor, AStaleIceReadingCountsAsUnknown) {
  FailsafeConfig cfg;
  cfg.startup_grace = 0.0;
  FailsafeSupervisor sup(cfg, floe::world::MissionBox{}, floe::world::paper_ridges());
  const MotionState s = at(150, 150, 12, 0);
  sup.ice_draft(0.0, 3.0);
  sup.update(0.05, s);  // engaged at once (no reference, no grace)
  EXPECT_TRUE(sup.failsafe().ice_known());
  EXPECT_DOUBLE_EQ(sup.failsafe().target_depth(), 12.0);
  sup.update(3.05, s);  // the reading is 3.05 s old > 3 s
  EXPECT_FALSE(sup.failsafe().ice_known());
  EXPECT_DOUBLE_EQ(sup.failsafe().target_depth(), 28.0);
}

// ---- config ----

namespace {

FailsafeConfig load(const std::string& yaml) {
  const auto doc = floe::core::ConfigDocument::from_string(yaml, "run.yaml");
  FailsafeConfig c;
  floe::control::load_failsafe_config(doc.section("control").section("failsafe"), c);
  return c;
}

std::string error_of(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const floe::core::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FailsafeConfigBlock, DefaultsAndKeys) {
  const FailsafeConfig d = load("control: {failsafe: {}}");
  EXPECT_DOUBLE_EQ(d.reference_max_age, 0.7);
  EXPECT_DOUBLE_EQ(d.ice_max_age, 3.0);
  EXPECT_DOUBLE_EQ(d.settings.speed, 1.5);
  EXPECT_TRUE(d.follow_horizon);
  EXPECT_NEAR(d.settings.max_heading_error, deg_to_rad(6.0), 1e-15);
  const FailsafeConfig c = load(
      "control: {failsafe: {reference_max_age: 1.5, ice_max_age: 5, startup_grace: 10, handback_time: 4,"
      " follow_horizon: false,"
      " speed: 1.2, loiter_radius: 40, ice_clearance: 4, ice_margin: 2, surface_margin: 0.5, floor_margin: 3,"
      " box_margin: 12, ridge_margin: 15, vertical_speed: 0.2, max_heading_error_deg: 5, turn_radius: 25,"
      " convergence_gain: 0.1, centre_spacing: 5}}");
  EXPECT_DOUBLE_EQ(c.reference_max_age, 1.5);
  EXPECT_DOUBLE_EQ(c.ice_max_age, 5.0);
  EXPECT_DOUBLE_EQ(c.startup_grace, 10.0);
  EXPECT_DOUBLE_EQ(c.handback_time, 4.0);
  EXPECT_FALSE(c.follow_horizon);
  EXPECT_DOUBLE_EQ(c.settings.speed, 1.2);
  EXPECT_DOUBLE_EQ(c.settings.loiter_radius, 40.0);
  EXPECT_DOUBLE_EQ(c.settings.ice_clearance, 4.0);
  EXPECT_DOUBLE_EQ(c.settings.ice_margin, 2.0);
  EXPECT_DOUBLE_EQ(c.settings.surface_margin, 0.5);
  EXPECT_DOUBLE_EQ(c.settings.floor_margin, 3.0);
  EXPECT_DOUBLE_EQ(c.settings.box_margin, 12.0);
  EXPECT_DOUBLE_EQ(c.settings.ridge_margin, 15.0);
  EXPECT_DOUBLE_EQ(c.settings.vertical_speed, 0.2);
  EXPECT_NEAR(c.settings.max_heading_error, deg_to_rad(5.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.settings.turn_radius, 25.0);
  EXPECT_DOUBLE_EQ(c.settings.convergence_gain, 0.1);
  EXPECT_DOUBLE_EQ(c.settings.centre_spacing, 5.0);
}

TEST(FailsafeConfigBlock, OneLineErrors) {
  EXPECT_EQ(error_of("control: {failsafe: {speed: 0}}"),
            "run.yaml: control.failsafe.speed: expected a number in [0.1, 3], got '0'");
  EXPECT_EQ(error_of("control: {failsafe: {max_heading_error_deg: 60}}"),
            "run.yaml: control.failsafe.max_heading_error_deg: expected a number in [0.5, 45], got '60'");
  EXPECT_EQ(error_of("control: {failsafe: {reference_max_age: -1}}"),
            "run.yaml: control.failsafe.reference_max_age: expected a number in [0.01, 3600], got '-1'");
  EXPECT_NE(error_of("control: {failsafe: {spead: 1}}").find("control.failsafe.spead"), std::string::npos);
}

// A reference that carries the STP's plan is followed along it for as long as
// the plan reaches (2 s at 10 steps of 0.2 s), so lost references do not
// engage the failsafe; then the failsafe engages, naming the plan's end.
TEST(Supervisor, FollowsTheStpPlanThroughLostReferencesThenEngages) {
  const MotionState s = at(150, 150, 12, 0);
  Reference r;
  r.position << 150, 150, 12;
  r.velocity << 2, 0, 0;
  r.horizon_dt = 0.2;
  r.horizon.assign(10, Eigen::Vector3d(2.0, 0.0, 0.0));
  FailsafeSupervisor sup(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  ASSERT_TRUE(sup.planner_reference(0.0, r));
  for (int k = 1; k <= 40; ++k) {
    const auto out = sup.update(0.05 * k, s);
    ASSERT_EQ(out.mode, FailsafeSupervisor::Mode::planner) << 0.05 * k;
    EXPECT_NEAR(out.reference->position.x(), 150.0 + 2.0 * 0.05 * k, 1e-9);
  }
  const auto out = sup.update(2.05, s);
  EXPECT_EQ(out.mode, FailsafeSupervisor::Mode::failsafe);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].text, "failsafe engaged: planner reference stale since 2.00 s");
  // follow_horizon: false gives every reference reference_max_age.
  FailsafeConfig strict;
  strict.follow_horizon = false;
  FailsafeSupervisor old(strict, floe::world::MissionBox{}, floe::world::paper_ridges());
  ASSERT_TRUE(old.planner_reference(0.0, r));
  EXPECT_EQ(old.update(0.7, s).mode, FailsafeSupervisor::Mode::planner);
  EXPECT_EQ(old.update(0.75, s).mode, FailsafeSupervisor::Mode::failsafe);
  // A plan shorter than reference_max_age does not shorten it.
  r.horizon.resize(2);
  FailsafeSupervisor short_plan(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  ASSERT_TRUE(short_plan.planner_reference(0.0, r));
  EXPECT_EQ(short_plan.update(0.7, s).mode, FailsafeSupervisor::Mode::planner);
  EXPECT_EQ(short_plan.update(0.75, s).mode, FailsafeSupervisor::Mode::failsafe);
}

TEST(Supervisor, RefusesAPlanThatIsNotFiniteOrHasNoStepLength) {
  FailsafeSupervisor sup(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  Reference r;
  r.position << 150, 150, 12;
  r.velocity << 2, 0, 0;
  r.horizon.assign(3, Eigen::Vector3d(2.0, 0.0, 0.0));
  EXPECT_FALSE(sup.planner_reference(1.0, r));  // steps without a step length
  r.horizon_dt = 0.2;
  r.horizon[2].y() = std::nan("");
  EXPECT_FALSE(sup.planner_reference(1.0, r));
  r.horizon[2].y() = 0.0;
  r.horizon_dt = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(sup.planner_reference(1.0, r));
  r.horizon_dt = 0.2;
  EXPECT_TRUE(sup.planner_reference(1.0, r));
}

TEST(Supervisor, NeverExtrapolatesBeyondTheAgeLimit) {
  FailsafeSupervisor sup(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  const MotionState s = at(150, 150, 12, 0);
  Reference r;
  r.position << 150, 150, 12;
  r.velocity << 2, 0, 0;
  EXPECT_FALSE(sup.planner_reference(500.0, r, 10.0));  // corrupt stamp: refused
  ASSERT_TRUE(sup.planner_reference(10.5, r, 10.0));    // 0.5 s ahead (a clock offset)
  const auto out = sup.update(9.0, s);                   // 1.5 s before the stamp: fresh (age 0)
  ASSERT_EQ(out.mode, FailsafeSupervisor::Mode::planner);
  EXPECT_NEAR(out.reference->position.x(), 150.0 - 2.0 * 0.7, 1e-12);  // back 0.7 s at most
}

TEST(FailsafeCircle, ABoxTooSmallForACircleGivesTheClearestOneAndKeepsLooking) {
  floe::world::MissionBox small;
  small.max = Eigen::Vector3d(60, 60, 30);  // a 40 m circle with 10 m margins needs 100 m
  UnderIceFailsafe f(FailsafeSettings{}, small, {});
  const MotionState s = at(30, 30, 12, 0);
  f.engage(0.0, s, 3.0);
  EXPECT_FALSE(f.circle_safe());
  EXPECT_NEAR((f.centre() - Eigen::Vector2d(30, 30)).norm(), 0.0, 1e-9);  // the box centre
  const Reference r = f.update(0.05, s, 3.0);
  EXPECT_TRUE(r.position.allFinite() && r.velocity.allFinite());
}

TEST(Supervisor, RefusesNonFiniteInputs) {
  FailsafeSupervisor sup(FailsafeConfig{}, floe::world::MissionBox{}, floe::world::paper_ridges());
  Reference bad;
  bad.position << std::nan(""), 0, 0;
  EXPECT_FALSE(sup.planner_reference(1.0, bad));
  EXPECT_FALSE(sup.reference_age().received());
  EXPECT_FALSE(sup.ice_draft(1.0, std::nan("")));  // a NaN sensor: the draft stays unknown
  EXPECT_FALSE(sup.ice_age().received());
  MotionState s = at(150, 150, 12, 0);
  s.nu(0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sup.update(1.0, s), std::invalid_argument);  // the caller checks its state first
}
