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

MissionBox MissionBox::inset(double margin) const {
  MissionBox b;
  b.min = min.array() + margin;
  b.max = max.array() - margin;
  return b;
}

double automatic_box_margin(double max_lead_m, double u_max_mps, double stp_period_s) {
  return max_lead_m + u_max_mps * stp_period_s;
}

}  // namespace floe::world
