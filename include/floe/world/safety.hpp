// Safety monitor: checks the TRUE vehicle position against the world at every
// simulator tick and reports episodes, not ticks.
//
// Conditions at (p, t), NED metres, p = [x, y, z], z depth:
//   clearance warning   a_ice(p, t) = z - t_ice(x, y, t) < min_clearance   (paper: 5 m)
//   ice collision       t_ice(x, y, t) > 0 and a_ice(p, t) <= 0  (touching or inside the ice;
//                       where t_ice = 0 there is open water: z <= 0 there is a box exit, not a collision)
//   ridge i collision   value_i(p, t) = (p - c_i(t))^T P_i (p - c_i(t)) < 1
//   box exit            p outside the mission box
// Each condition is an episode: ONE event when it starts (cleared = false)
// and, if report_cleared, one when it ends (cleared = true); ridges are
// tracked one by one. Event times:
//   t_s        the first check time at which the new state held (tick granularity);
//   t_cross_s  the crossing refined by bisection on the straight segment
//              between the previous and the current check (position and time
//              interpolated linearly, refine_iterations halvings; equals t_s
//              on the first check or when refine_iterations = 0).
// The first check only opens episodes for conditions that already hold.
//
// Running statistics (SafetyStats) over all checks: minimum clearance and
// when, minimum over ridges of value and when (and which ridge), episode
// counts and times. Time in a condition is sample-and-hold: the interval
// [t_prev, t] counts when the condition held at t_prev.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/world/world.hpp"

namespace floe::world {

struct SafetyConfig {
  double min_clearance_m = 5.0;  // a_ice,max of the paper (m)
  bool report_cleared = true;    // also report the end of each episode
  int refine_iterations = 40;    // bisection halvings for t_cross_s (0: off)
};

// Reads the block (e.g. `safety: {min_clearance: 5, report_cleared: true, refine_iterations: 40}`)
// and calls r.finish().
void load_safety_config(floe::core::ConfigReader r, SafetyConfig& cfg);

enum class SafetyEventKind { ClearanceWarning, CollisionIce, CollisionRidge, LeftBox };
const char* to_string(SafetyEventKind kind);  // "clearance_warning", "collision_ice", ...

struct SafetyEvent {
  double t_s = 0.0;           // first check time at which the new state held (s)
  double t_cross_s = 0.0;     // refined crossing time (s), in (t_prev, t_s]
  SafetyEventKind kind = SafetyEventKind::ClearanceWarning;
  bool cleared = false;       // false: the condition started; true: it ended
  int ridge = -1;             // ridge index for CollisionRidge, else -1
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // true position at t_s (m), NED
  // ClearanceWarning, CollisionIce: a_ice (m); CollisionRidge: value (-);
  // LeftBox: distance outside the box (m, 0 when cleared). All at t_s.
  double value = 0.0;
  std::string text;           // one line, e.g. "collision with ridge 0 (value 0.98) at [92.9, 100.0, 5.0]"
};

struct SafetyStats {
  long checks = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double t_min_clearance_s = 0.0;
  Eigen::Vector3d p_min_clearance = Eigen::Vector3d::Zero();
  double min_ridge_value = std::numeric_limits<double>::infinity();  // +inf without ridges
  double t_min_ridge_value_s = 0.0;
  int min_ridge_index = -1;
  int clearance_warnings = 0;  // warning episodes started
  int ice_collisions = 0;      // ice-collision episodes started
  int ridge_collisions = 0;    // ridge-collision episodes started (all ridges)
  int box_exits = 0;           // box-exit episodes started
  double time_in_warning_s = 0.0;
  double time_in_collision_s = 0.0;   // in ice or in any ridge
  double time_outside_box_s = 0.0;
};

class SafetyMonitor {
 public:
  // `world` must outlive the monitor.
  explicit SafetyMonitor(const World& world, const SafetyConfig& cfg = {});

  // One check at mission time t_s (s), strictly increasing across calls
  // (std::invalid_argument otherwise), with the TRUE position (m, NED).
  // Returns the events that started or ended since the previous check, in
  // the order warning, ice, ridges by index, box.
  std::vector<SafetyEvent> check(double t_s, const Eigen::Vector3d& position);

  const SafetyStats& stats() const { return stats_; }
  const SafetyConfig& config() const { return cfg_; }
  bool in_warning() const { return warning_; }
  bool in_collision() const;
  bool outside_box() const { return outside_; }

 private:
  const World* world_;
  SafetyConfig cfg_;
  SafetyStats stats_;
  bool first_ = true;
  double t_prev_ = 0.0;
  Eigen::Vector3d p_prev_ = Eigen::Vector3d::Zero();
  bool warning_ = false, ice_ = false, outside_ = false;
  std::vector<char> in_ridge_;
};

}  // namespace floe::world
