// The mission box: the axis-aligned volume the vehicle must stay in.
// NED metres: x north, y east, z depth (positive down). Paper Table 1:
// x, y in [0, 300] m, z in [0, 30] m.
#pragma once

#include <Eigen/Core>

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
};

}  // namespace floe::world
