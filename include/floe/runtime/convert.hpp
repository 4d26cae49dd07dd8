// Conversions between floe_msgs and the core types (process layer only).
#pragma once

#include <floe_msgs/vehicle_state_t.hpp>

#include "floe/core/vehicle_types.hpp"

namespace floe::runtime {

inline floe::core::MotionState to_motion_state(const floe_msgs::vehicle_state_t& m) {
  floe::core::MotionState s;
  for (int i = 0; i < 6; ++i) {
    s.eta[i] = m.eta[i];
    s.nu[i] = m.nu[i];
  }
  return s;
}

inline void fill_vehicle_state(floe_msgs::vehicle_state_t& m, const floe::core::MotionState& s) {
  for (int i = 0; i < 6; ++i) {
    m.eta[i] = s.eta[i];
    m.nu[i] = s.nu[i];
  }
}

}  // namespace floe::runtime
