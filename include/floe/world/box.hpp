// The mission box: the axis-aligned volume the vehicle must stay in.
// NED metres: x north, y east, z depth (positive down). Paper Table 1:
// x, y in [0, 300] m, z in [0, 30] m.
#pragma once

#include <Eigen/Core>

#include "floe/core/config.hpp"

namespace floe::world {

struct MissionBox {
  Eigen::Vector3d min{0.0, 0.0, 0.0};      // (m) NED
  Eigen::Vector3d max{300.0, 300.0, 30.0};  // (m) NED

  // min <= p <= max componentwise (the faces belong to the box).
  bool contains(const Eigen::Vector3d& p) const;
  // Euclidean distance from p to the box (m); 0 when p is inside.
  double distance_outside(const Eigen::Vector3d& p) const;
  Eigen::Vector3d size() const { return max - min; }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  // The box shrunk by `margin` (m) on all six faces (an axis whose faces
  // would cross collapses to its centre: empty() then says so).
  MissionBox inset(double margin) const;
  // Some axis has min > max (nothing is inside).
  bool empty() const { return (min.array() > max.array()).any(); }
};

// Reads a `box: {x: [min, max], y: [...], z: [...]}` block (min < max) and
// calls r.finish(); absent axes keep `box`'s values.
void load_mission_box(floe::core::ConfigReader r, MissionBox& box);

// planner.box_margin: auto. The planners keep their position bounds this far
// inside the mission box, so that the true vehicle stays inside it: the STP's
// lead rule holds the vehicle within max_lead (stp.max_lead) of the planner
// state it tracks, and between two STP cycles (stp_period = 1 / stp.rate)
// the vehicle moves up to u_max (the top of planner.bounds.u) before the next
// pull. Margin = max_lead + u_max * stp_period (the paper: 4 + 2 * 0.2 = 4.4 m).
double automatic_box_margin(double max_lead_m, double u_max_mps, double stp_period_s);

}  // namespace floe::world
