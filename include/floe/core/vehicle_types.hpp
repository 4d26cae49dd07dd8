// Small types shared by the vehicle model, the controllers and the processes.
#pragma once

#include <Eigen/Core>

namespace floe::core {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Commands to the REMUS-100 actuators (what floe-control sends, floe-sim applies).
struct ActuatorCommand {
  double rudder_rad = 0.0;  // delta_r,c; > 0 turns to starboard (psi increases)
  double stern_rad = 0.0;   // delta_s,c; > 0 pitches the nose down (the vehicle dives)
  double rpm = 0.0;         // n_c, propeller speed command (rev/min); > 0 forward
};

// Rigid-body motion of the vehicle.
struct MotionState {
  Vector6d eta = Vector6d::Zero();  // [x, y, z, phi, theta, psi]: NED position (m), zyx Euler angles (rad)
  Vector6d nu = Vector6d::Zero();   // [u, v, w, p, q, r]: body-frame linear (m/s) and angular (rad/s) velocity
};

}  // namespace floe::core
