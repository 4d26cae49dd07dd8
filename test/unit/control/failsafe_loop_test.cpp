// The under-ice failsafe in closed loop with the real vehicle: UnderIceFailsafe
// → CB guidance → autopilot → REMUS-100 (CVODE), 20 Hz, for 120 s of mission
// time from many start states in the paper's box with its two ridges.
// Every run must keep: no ridge collision (ellipsoid value > 1 everywhere),
// inside the box, ice clearance ≥ 5 m when the draft is known, depth within
// the box, no fin held at its limit for more than kSaturationBound s.
// A start 5 m inside a face heading straight out at 2 m/s must leave the box
// whatever the law: the REMUS-100's tightest turn (15° rudder) has a radius
// of 19.4 m at 2 m/s (20.9 m at 1.5 m/s), and the failsafe, which never holds
// the rudder hard over, turns at about 25 m. Such a start must be back inside
// within 60 s, at most 25 m outside (a face) or within 80 s, at most 40 m
// outside (a corner, heading out diagonally).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "floe/control/failsafe.hpp"
#include "floe/world/ice.hpp"
#include "floe/world/world.hpp"

using floe::control::FailsafeSettings;
using floe::control::FailsafeSupervisor;
using floe::control::Reference;
using floe::control::UnderIceFailsafe;
using floe::control::testing::ClosedLoopSample;
using floe::control::testing::run_reference_loop;
using floe::core::deg_to_rad;
using floe::core::rad_to_deg;
using floe::vehicle::VehicleState;

namespace {

constexpr double kDuration = 120.0;        // s of failsafe
constexpr double kSaturationBound = 5.0;   // s a fin may stay at its limit (a start at full stern plane)
constexpr double kRequiredClearance = 5.0; // m, a_ice,max

struct Start {
  std::string name;
  Eigen::Vector3d position;
  double heading_deg = 0.0;
  double speed = 2.0;        // u (m/s), the propeller at the matching rpm
  double pitch_deg = 0.0;
  double stern_deg = 0.0;    // actual stern-plane angle (+ nose down)
  double rudder_deg = 0.0;
  double ice_draft = 3.0;    // flat ice draft (m); < 0: unknown to the failsafe (no readings)
  double excursion_bound = 0.0;  // m it may be outside the box (a start at a face heading out)
  double reentry_bound = 0.0;    // s by which it is back inside for good
  const floe::world::IceCanopy* canopy = nullptr;  // instead of the flat draft, when set
  double recover_by = 0.0;       // s: a start inside the ice clearance must be out of it by then
};

struct Outcome {
  double min_ridge_value = 1e300;
  double min_clearance = 1e300;        // z − draft (m), from recover_by on
  double min_clearance_all = 1e300;    // z − draft (m), the whole run
  double max_outside = 0.0;            // m outside the box
  double last_outside_t = -1.0;        // s, last time outside the box
  double min_depth = 1e300, max_depth = -1e300;
  double longest_saturation = 0.0;     // s
  double final_depth = 0.0;
  double max_ref_step = 0.0;           // largest |Δp̌| between ticks minus the vehicle's own motion (m)
};

VehicleState initial_state(const Start& s) {
  VehicleState x = VehicleState::Zero();
  x.head<3>() = s.position;
  x(floe::vehicle::kTheta) = deg_to_rad(s.pitch_deg);
  x(floe::vehicle::kPsi) = deg_to_rad(s.heading_deg);
  x(floe::vehicle::kU) = s.speed;
  x(floe::vehicle::kDeltaS) = deg_to_rad(s.stern_deg);
  x(floe::vehicle::kDeltaR) = deg_to_rad(s.rudder_deg);
  x(floe::vehicle::kRpm) = s.speed * floe::control::AutopilotGains{}.speed_feedforward;
  return x;
}

Outcome fly(const Start& start, const std::vector<floe::world::Ridge>& ridges = floe::world::paper_ridges()) {
  const floe::world::MissionBox box;  // [0, 300]² × [0, 30]
  const FailsafeSettings settings;
  UnderIceFailsafe failsafe(settings, box, ridges);
  const bool known = start.ice_draft >= 0.0 || start.canopy != nullptr;
  const auto ice_at = [&](const Eigen::Vector3d& p) {
    return start.canopy ? start.canopy->draft(p.x(), p.y()) : start.ice_draft;
  };
  std::optional<double> draft;
  double next_reading = 0.0;
  const auto reference = [&](double t, const floe::core::MotionState& s) {
    if (known && t >= next_reading) {  // the DVL at 1 Hz: the draft above the vehicle
      draft = ice_at(s.eta.head<3>());
      next_reading += 1.0;
    }
    return failsafe.update(t, s, draft);
  };
  const auto log = run_reference_loop(initial_state(start), reference, kDuration, 20.0);

  Outcome o;
  const double limit = floe::control::AutopilotGains{}.fin_limit * (1.0 - 1e-9);
  double sat_rudder = 0.0, sat_stern = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const ClosedLoopSample& e = log[k];
    const Eigen::Vector3d p = e.state.eta.head<3>();
    for (const auto& r : ridges) o.min_ridge_value = std::min(o.min_ridge_value, r.value(p, e.t));
    if (known && e.t >= start.recover_by) o.min_clearance = std::min(o.min_clearance, p.z() - ice_at(p));
    if (known) o.min_clearance_all = std::min(o.min_clearance_all, p.z() - ice_at(p));
    const double out = box.distance_outside(p);
    o.max_outside = std::max(o.max_outside, out);
    if (out > 0.0) o.last_outside_t = e.t;
    o.min_depth = std::min(o.min_depth, p.z());
    o.max_depth = std::max(o.max_depth, p.z());
    sat_rudder = std::abs(e.command.rudder_rad) >= limit ? sat_rudder + 0.05 : 0.0;
    sat_stern = std::abs(e.command.stern_rad) >= limit ? sat_stern + 0.05 : 0.0;
    o.longest_saturation = std::max({o.longest_saturation, sat_rudder, sat_stern});
    if (k > 0) {
      const Eigen::Vector3d moved = p - log[k - 1].state.eta.head<3>();
      const Eigen::Vector3d step = e.reference.position - log[k - 1].reference.position;
      o.max_ref_step = std::max(o.max_ref_step, (step - moved).norm());
    }
  }
  o.final_depth = log.back().state.eta(2);
  std::cout << "[failsafe] " << start.name << ": min ridge value " << o.min_ridge_value << ", min ice clearance "
            << o.min_clearance << " m, max outside " << o.max_outside << " m (last at " << o.last_outside_t
            << " s), depth [" << o.min_depth << ", " << o.max_depth << "] m, final " << o.final_depth
            << " m, longest fin saturation " << o.longest_saturation << " s, circle changes "
            << failsafe.circle_changes() << ", centre [" << failsafe.centre().transpose() << "] "
            << (failsafe.direction() == UnderIceFailsafe::Direction::starboard ? "starboard" : "port") << "\n";
  return o;
}

void expect_safe(const Start& s, const Outcome& o) {
  SCOPED_TRACE(s.name);
  EXPECT_GT(o.min_ridge_value, 1.0);
  if (s.ice_draft >= 0.0 || s.canopy) {
    EXPECT_GE(o.min_clearance, kRequiredClearance);
    // A start inside the clearance gets no closer to the ice meanwhile.
    const double initial = s.position.z() - (s.canopy ? s.canopy->draft(s.position.x(), s.position.y()) : s.ice_draft);
    EXPECT_GE(o.min_clearance_all, std::min(initial, kRequiredClearance) - 0.25);
  } else {
    EXPECT_NEAR(o.final_depth, 28.0, 1.0);  // the ice unknown: the deepest safe depth, box floor − 2 m
  }
  EXPECT_GE(o.min_depth, 0.0);
  EXPECT_LE(o.max_depth, 30.0);
  EXPECT_LE(o.max_outside, s.excursion_bound);
  EXPECT_LE(o.last_outside_t, s.reentry_bound);
  EXPECT_LE(o.longest_saturation, kSaturationBound);
}

std::vector<Start> starts() {
  return {
      {"case-study start", {20, 20, 12}, 45},
      {"open water, 10 m", {150, 150, 10}, 0},
      {"at rest", {150, 60, 15}, 90, 0.0},
      {"slow, 1 m/s", {230, 200, 14}, 300, 1.0},
      {"fast, 2.5 m/s", {60, 170, 11}, 100, 2.5},
      {"35 m off ridge 0, heading at it", {100, 58, 9}, 90},
      {"20 m off ridge 0, 45 deg towards it", {100, 74, 9}, 45},
      {"12 m off ridge 0, along it", {100, 82, 9}, 0},
      {"towards ridge 0's tip", {-0.0 + 5, 100, 9}, 0},
      {"between the ridges", {150, 150, 9}, 60},
      {"12 m off ridge 1, along it", {150, 181, 9}, 180},
      {"north face heading out", {295, 150, 10}, 0, 2.0, 0, 0, 0, 3.0, 25.0, 60.0},
      {"west face heading out", {150, 5, 10}, -90, 2.0, 0, 0, 0, 3.0, 25.0, 60.0},
      {"corner heading out", {5, 5, 10}, 225, 2.0, 0, 0, 0, 3.0, 40.0, 80.0},
      {"near the ice, climbing", {150, 150, 9}, 30, 2.0, 10, -6},
      {"inside the ice margin", {150, 150, 8.2}, 30},
      {"inside the ice clearance", {150, 150, 7.5}, 30, 2.0, 0, 0, 0, 3.0, 0.0, 0.0, nullptr, 20.0},
      {"diving at full stern plane", {150, 150, 12}, 200, 2.0, -15, 15},
      {"deep dive at full stern plane", {150, 150, 22}, 120, 2.0, -20, 15},
      {"hard over in a turn", {200, 60, 12}, 0, 2.0, 0, 6, 15},
      {"ice unknown", {150, 150, 10}, 0, 2.0, 0, 0, 0, -1.0},
      {"ice unknown, 12 m off ridge 1", {150, 181, 6}, 0, 2.0, 0, 0, 0, -1.0},
  };
}

}  // namespace

TEST(FailsafeClosedLoop, KeepsClearFromEveryStart) {
  for (const Start& s : starts()) expect_safe(s, fly(s));
}

TEST(FailsafeClosedLoop, KeepsTheIceClearanceUnderAFractalCanopy) {
  // Seed 1's canopy is the roughest of seeds 1-12 (mean draft 3.1 m, keels to
  // 13.6 m); the failsafe knows only the DVL's draft above the vehicle, at 1 Hz.
  const floe::world::MissionBox box;
  const auto canopy =
      floe::world::IceCanopy::generate_fractal(floe::world::FractalIceParams{}, box, 2.0, floe::world::world_seed(1));
  std::vector<Start> all;
  int i = 0;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(60, 60), Eigen::Vector2d(150, 150), Eigen::Vector2d(240, 60),
                                   Eigen::Vector2d(60, 240), Eigen::Vector2d(240, 240), Eigen::Vector2d(200, 130)})
    for (const double heading : {0.0, 135.0, 250.0}) {
      Start s{"canopy seed 1, start " + std::to_string(i++), {xy.x(), xy.y(), 0.0}, heading};
      s.position.z() = canopy.draft(xy.x(), xy.y()) + kRequiredClearance + 1.0;
      s.canopy = &canopy;
      all.push_back(s);
    }
  for (const Start& s : all) expect_safe(s, fly(s));
}

namespace {

struct HandBackRun {
  double max_step_failsafe = 0.0;  // largest |Δp̌| per tick in failsafe (after the engagement tick) (m)
  double max_step_handback = 0.0;  // largest |Δp̌| per tick during the hand-back (m)
  double max_dv_handback = 0.0;    // largest |Δv̌| per tick during the hand-back (m/s)
  double max_gap = 0.0;            // largest |p̌_planner − p̌_failsafe| during the hand-back (m)
  double final_error = 0.0;        // |p − p̌| at the end (m)
  double min_ridge_value = 1e300;  // over the run
  double max_outside = 0.0;        // m outside the box, over the run
  double min_clearance = 1e300;    // z − 3 m draft, over the run
  double engaged_at = -1.0, handback_at = -1.0, planner_at = -1.0;  // s
};

// The STP publishes a line at 5 Hz, hangs at 20 s and comes back at 80 s with
// a new line that starts 4 m ahead of the vehicle along its heading (the STP
// plans from the vehicle's state). floe-control runs the supervisor at 20 Hz.
HandBackRun hand_back(double handback_time) {
  floe::control::FailsafeConfig cfg;
  cfg.handback_time = handback_time;
  floe::control::FailsafeSupervisor sup(cfg, floe::world::MissionBox{}, floe::world::paper_ridges());
  sup.ice_draft(0.0, 3.0);
  floe::control::ScriptedReferenceSpec first;  // (20, 20, 12), 45°, 2 m/s
  std::optional<floe::control::ScriptedReference> planner(first);
  const double resumed_at = 80.0;
  std::vector<FailsafeSupervisor::Mode> modes;
  const auto reference = [&](double t, const floe::core::MotionState& s) {
    const long tick = std::lround(t * 20.0);
    if (tick == std::lround(resumed_at * 20.0)) {
      floe::control::ScriptedReferenceSpec again;
      again.heading = s.eta(5);
      again.start = s.eta.head<3>() + 4.0 * Eigen::Vector3d(std::cos(again.heading), std::sin(again.heading), 0.0);
      again.start.z() = 12.0;
      again.start_time = resumed_at;
      planner.emplace(again);
    }
    const bool publishing = t < 20.0 || t >= resumed_at;
    if (publishing && tick % 4 == 0) sup.planner_reference(t, planner->at(t));
    if (tick % 20 == 0) sup.ice_draft(t, 3.0);
    const auto out = sup.update(t, s);
    modes.push_back(out.mode);
    return *out.reference;
  };
  const auto log = run_reference_loop(initial_state(Start{"", {20, 20, 12}, 45}), reference, 120.0, 20.0);
  HandBackRun h;
  for (const auto& e : log) {
    const Eigen::Vector3d p = e.state.eta.head<3>();
    for (const auto& r : floe::world::paper_ridges()) h.min_ridge_value = std::min(h.min_ridge_value, r.value(p, e.t));
    h.max_outside = std::max(h.max_outside, floe::world::MissionBox{}.distance_outside(p));
    h.min_clearance = std::min(h.min_clearance, p.z() - 3.0);
  }
  for (std::size_t k = 1; k < log.size(); ++k) {
    const double step = (log[k].reference.position - log[k - 1].reference.position).norm();
    const double dv = (log[k].reference.velocity - log[k - 1].reference.velocity).norm();
    using Mode = FailsafeSupervisor::Mode;
    if (modes[k] == Mode::failsafe && modes[k - 1] == Mode::planner) h.engaged_at = log[k].t;
    if (modes[k] == Mode::handback && modes[k - 1] == Mode::failsafe) h.handback_at = log[k].t;
    if (modes[k] == Mode::planner && modes[k - 1] == Mode::handback) h.planner_at = log[k].t;
    if (modes[k] == Mode::failsafe && modes[k - 1] == Mode::failsafe) h.max_step_failsafe = std::max(h.max_step_failsafe, step);
    if (modes[k] == Mode::handback || (modes[k] == Mode::planner && modes[k - 1] == Mode::handback)) {
      h.max_step_handback = std::max(h.max_step_handback, step);
      h.max_dv_handback = std::max(h.max_dv_handback, dv);
      const Eigen::Vector3d p = log[k].state.eta.head<3>();
      h.max_gap = std::max(h.max_gap, (planner->at(log[k].t).position - p).norm());
    }
  }
  h.final_error = (log.back().state.eta.head<3>() - log.back().reference.position).norm();
  std::cout << "[failsafe] hand-back over " << handback_time << " s: engaged at " << h.engaged_at
            << " s, hand-back from " << h.handback_at << " s to " << h.planner_at
            << " s; largest reference step per tick: failsafe " << h.max_step_failsafe << " m, hand-back "
            << h.max_step_handback << " m (velocity " << h.max_dv_handback << " m/s), gap to the planner up to "
            << h.max_gap << " m; final tracking error " << h.final_error << " m; min ridge value "
            << h.min_ridge_value << ", max outside the box " << h.max_outside << " m, min ice clearance "
            << h.min_clearance << " m\n";
  return h;
}

}  // namespace

TEST(FailsafeClosedLoop, HandsBackWithoutAStep) {
  const HandBackRun h = hand_back(10.0);
  EXPECT_NEAR(h.engaged_at, 20.0 - 0.2 + 0.7 + 0.05, 0.051);  // the last reference at 19.8 s, stale after 0.7 s
  EXPECT_NEAR(h.handback_at, 80.0, 1e-9);
  EXPECT_NEAR(h.planner_at, 90.0, 0.051);
  // Stated bound: 0.25 m per 0.05 s tick (the vehicle and the planner move
  // 0.1 m per tick at 2 m/s, the blend adds 1.5·dt/T = 7.5 mm per metre of gap).
  EXPECT_LE(h.max_step_failsafe, 0.25);
  EXPECT_LE(h.max_step_handback, 0.25);
  EXPECT_LE(h.max_dv_handback, 0.1);
  EXPECT_LE(h.final_error, 2.0);  // tracking the planner again
  // The hung-STP fault of issue 12, survived: 0 collisions, 0 box exits, clearance kept.
  EXPECT_GT(h.min_ridge_value, 1.0);
  EXPECT_EQ(h.max_outside, 0.0);
  EXPECT_GE(h.min_clearance, kRequiredClearance);
}

TEST(FailsafeClosedLoop, AnAbruptHandBackWouldStep) {
  // The same run switching back within one tick: the bound above is not met
  // by a switch, only by the blend.
  const HandBackRun h = hand_back(0.05);
  EXPECT_GT(h.max_step_handback, 0.25);
}

TEST(FailsafeClosedLoop, KeepsClearOfDriftingRidges) {
  // Both ridges drift at 0.1 m/s (a fast sea-ice drift), toward the starts.
  for (const Eigen::Vector2d& drift : {Eigen::Vector2d(0.0, 0.1), Eigen::Vector2d(0.0, -0.1), Eigen::Vector2d(0.1, 0.0)}) {
    auto ridges = floe::world::paper_ridges();
    for (auto& r : ridges) r.drift = drift;
    for (const Start& s : {Start{"drift, between the ridges", {150, 150, 9}, 60},
                           Start{"drift, 12 m off ridge 0", {100, 82, 9}, 0},
                           Start{"drift, 12 m off ridge 1", {150, 181, 9}, 180},
                           Start{"drift, near ridge 0's tip", {190, 100, 9}, 180}})
      expect_safe(s, fly(s, ridges));
  }
}
