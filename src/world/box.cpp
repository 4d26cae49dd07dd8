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

MissionBox MissionBox::inset(double horizontal, double vertical) const {
  MissionBox b;
  const Eigen::Vector3d m(horizontal, horizontal, vertical);
  b.min = min + m;
  b.max = max - m;
  return b;
}

BoxMargin automatic_box_margin(double max_lead_m, double u_max_mps, double stp_period_s, double ridge_margin_m) {
  const double lead = max_lead_m + u_max_mps * stp_period_s;
  return BoxMargin{ridge_margin_m + lead, lead};
}

}  // namespace floe::world
