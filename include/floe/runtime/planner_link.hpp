// What floe-ltp and floe-stp share: the `planner` block of the run file and
// the conversions between floe_msgs and the planning library.
//
//   planner:
//     kind: adaptive              # adaptive (the paper's GP-based LTP) | lawnmower (baseline survey)
//     bounds: {x: [0, 300], y: [0, 300], z: [0, 30], theta_deg: [-15, 15],
//              u: [2, 2], q_deg: [-8.6, 8.6], r_deg: [-8.6, 8.6]}        # Table 1
//     min_clearance: 5.0          # m, a_ice,max: required ice clearance (paper 4.2)
//     clearance_margin: 1.0       # m added in the planners, so tracking error and
//                                 # the canopy changing between DVL readings do not
//                                 # take the true vehicle below min_clearance
//     ridge_margin: 12.0          # m added to every ridge semi-axis in the planners. An
//                                 # ellipsoid inflated by m keeps its surface >= 0.64 m from
//                                 # the paper's ridge (75 x 7.5 x 15 m; 12 m -> 7.7 m). It must
//                                 # cover how far the vehicle runs wide of the planner state:
//                                 # the REMUS-100 turns at most 5.8 deg/s at 2 m/s (radius
//                                 # 19 m), the planners' bound allows 8.6 deg/s (13 m), so in a
//                                 # turn along a ridge it lags up to 9.4 m toward it (8 m
//                                 # margin, seeds 7 and 8: ridge collisions)
//     box_margin: auto            # m >= 0 or auto: the planners' x, y, z bounds are planner.bounds
//                                 # narrowed to world.box shrunk by this on every face, so the
//                                 # vehicle, which runs wide of the planner state, stays in the box.
//                                 # auto (world::automatic_box_margin): L = stp.max_lead + u_max / stp.rate
//                                 # on the z faces, ridge_margin + L on the x, y faces
//                                 # (the paper: 4.4 m and 16.4 m)
//     default_draft: 0.0          # m, t_ice used before the first DVL reading / on no return
//     lawnmower: {box_min: [30, 30], box_max: [270, 270], spacing: 40, depths: [10],
//                 along: north, capture_radius: 8,   # kind: lawnmower (planning/lawnmower.hpp)
//                 escape: false}   # the escape rule; floe campaign run sets true
//
// The ice draft the planners use is t_ice = z - a_ice from the latest DVL
// reading (paper 4.2); with no return (ice farther than the DVL's range)
// it is max(0, z - max_range).
#pragma once

#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>

#include <optional>
#include <string>

#include "floe/core/config.hpp"
#include "floe/planning/lawnmower.hpp"
#include "floe/planning/planners.hpp"
#include "floe/planning/problem.hpp"
#include "floe/planning/solver.hpp"
#include "floe/world/box.hpp"

namespace floe::runtime {

enum class PlannerKind { Adaptive, Lawnmower };

struct PlannerSettings {
  PlannerKind kind = PlannerKind::Adaptive;
  floe::planning::Bounds bounds;
  double min_clearance = 5.0;
  double clearance_margin = 1.0;
  double ridge_margin = 12.0;
  double default_draft = 0.0;
  std::optional<double> box_margin;         // planner.box_margin (m); none: auto (apply_box_margin)
  floe::planning::LawnmowerSpec lawnmower;  // kind: lawnmower
};

// Reads the top-level `planner` block (absent: defaults) and calls finish().
void load_planner_settings(floe::core::ConfigReader r, PlannerSettings& s);

// The box margin of a run document: planner.box_margin on every face, or
// for auto world::automatic_box_margin(stp.max_lead, planner.bounds.u's top,
// 1 / stp.rate, planner.ridge_margin) with the stp block's values (or its defaults).
floe::world::BoxMargin box_margin(const floe::core::ConfigDocument& doc, const PlannerSettings& s);
// Narrows s.bounds.{x, y, z} to world.box (the run's mission box) shrunk by
// box_margin(doc, s), and returns that margin. ConfigError (naming
// planner.box_margin) when nothing is left, or when the lawnmower's survey
// (box_min, box_max, depths) is not inside the narrowed bounds.
floe::world::BoxMargin apply_box_margin(const floe::core::ConfigDocument& doc, PlannerSettings& s);

// A planner process's solver options from its `solver` block (planning/config.hpp):
// the wall-time bound max_wall_time_s applies in realtime only - lockstep
// solves are bounded by max_iter alone, so that runs repeat exactly on any
// machine - and solve times are measured on the wall clock.
floe::planning::SolverOptions process_solver_options(floe::planning::SolverOptions configured, bool lockstep);

// The constraints the planners use now.
floe::planning::Constraints make_constraints(const PlannerSettings& s, const std::optional<floe_msgs::ice_altitude_t>& ice,
                                             const std::optional<floe_msgs::ridge_detections_t>& ridges);
double ice_draft(const PlannerSettings& s, const std::optional<floe_msgs::ice_altitude_t>& ice);
// A DVL reading the planners may use: finite depth and range, and a finite altitude when it has a return.
bool usable_ice_reading(const floe_msgs::ice_altitude_t& m);

// plan_t <-> Plan (t0 = utime, dt, initial_state, inputs, states).
floe_msgs::plan_t to_message(const floe::planning::Plan& plan, const std::string& planner);
floe::planning::Plan from_message(const floe_msgs::plan_t& m);
std::int8_t status_code(floe::planning::SolveStatus s);

}  // namespace floe::runtime
