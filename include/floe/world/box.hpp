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
  // The box shrunk by `horizontal` (m) on its x and y faces and `vertical`
  // on its z faces (an axis whose faces cross: empty() says so).
  MissionBox inset(double horizontal, double vertical) const;
  // Some axis has min > max (nothing is inside).
  bool empty() const { return (min.array() > max.array()).any(); }
};

// Reads a `box: {x: [min, max], y: [...], z: [...]}` block (min < max) and
// calls r.finish(); absent axes keep `box`'s values.
void load_mission_box(floe::core::ConfigReader r, MissionBox& box);

// planner.box_margin: how far inside the mission box the planners keep their
// position bounds, so that the true vehicle stays in it.
struct BoxMargin {
  double horizontal = 0.0;  // m, on the x and y faces
  double vertical = 0.0;    // m, on the z faces
};
// auto: the STP's lead rule holds the vehicle within max_lead (stp.max_lead)
// of the planner state, and between two STP cycles (stp_period = 1 /
// stp.rate) the vehicle moves up to u_max (planner.bounds.u's top): the lead
// bound L = max_lead + u_max * stp_period (the paper: 4.4 m), vertically.
// Horizontally the vehicle also turns wider than the planners' tightest turn
// (the REMUS-100: 19.4 m at full rudder against 13.3 m at the paper's
// 8.6 deg/s), which planner.ridge_margin covers along a ridge; at a face the
// planner state stops on its bound while the vehicle, up to L behind it,
// is still turning: ridge_margin + L (the paper: 16.4 m; measured: a vehicle
// heading into a face at 70 deg ran 11.9 m past the planners' bound).
BoxMargin automatic_box_margin(double max_lead_m, double u_max_mps, double stp_period_s, double ridge_margin_m);

}  // namespace floe::world
