#include "floe/world/box.hpp"

namespace floe::world {

bool MissionBox::contains(const Eigen::Vector3d& p) const {
  return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
}

double MissionBox::distance_outside(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d below = (min - p).cwiseMax(0.0);
  const Eigen::Vector3d above = (p - max).cwiseMax(0.0);
  return (below + above).norm();
}

}  // namespace floe::world
