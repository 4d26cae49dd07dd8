// REMUS-100 6-DOF vehicle model (Fossen's Python Vehicle Simulator version),
// as specified in shared/spec/remus100.md. Section numbers (§) refer to it.
//
// Frames: NED {n} (x north, y east, z down = depth); body {b} (x forward,
// y starboard, z down) with its origin CO at the hull's geometric centre. The
// CG is 2 cm below the CO, the CB is at the CO. zyx Euler angles (roll phi,
// pitch theta > 0 nose up, yaw psi > 0 clockwise seen from above). SI units,
// radians; the propeller speed is in rpm. Angles are never wrapped.
//
// State x (15): eta = [x y z phi theta psi] (m, rad), nu = [u v w p q r]
// (body m/s, rad/s), actuators a = [delta_r delta_s n] (rad, rad, rpm).
//
// One right-hand-side evaluation (§7):
//   nu_c   = [Vc cos(beta_c - psi), Vc sin(beta_c - psi), 0, 0, 0, 0]   current in {b}
//   nu_c'  = [r v_c, -r u_c, 0, 0, 0, 0]                                 (constant NED current)
//   nu_r   = nu - nu_c;  U = |(u,v,w)| (ground),  U_r = |(u_r,v_r,w_r)|,  alpha = atan2(w_r, u_r)
//   a_eff  = clamp(a, -a_max, a_max)                                     saturation on the STATE
//   nu'    = nu_c' + M^-1 [ tau(a_eff, U, nu_r) + tau_liftdrag(nu_r) + tau_crossflow(nu_r)
//                           - (C_RB(nu_r) + C_A(nu_r)) nu_r - D(U_r) nu_r - g(eta) ]
//   a'     = (a_cmd - a_eff) / [T_delta, T_delta, T_n]
//   p'     = R_zyx(phi, theta, psi) [u v w],  Theta' = T(phi, theta) [p q r]   (ground nu)
// with M = M_RB + M_A constant (inverted once), C(M, nu) the Fossen m2c form,
// C_A with the 8 Munk entries zeroed, D diagonal with exp(-3 U_r) on surge and
// sway only, the propeller roll torque divided by 10, and 21 end-inclusive
// cross-flow strips (§4-§6, quirks in §11).
#pragma once

#include <Eigen/Core>
#include <array>

#include "floe/core/angles.hpp"
#include "floe/core/vehicle_types.hpp"

namespace floe::vehicle {

using Vector6d = floe::core::Vector6d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix3d = Eigen::Matrix3d;
using Vector3d = Eigen::Vector3d;

// [x y z phi theta psi u v w p q r delta_r delta_s n]
using VehicleState = Eigen::Matrix<double, 15, 1>;
inline constexpr int kX = 0, kY = 1, kZ = 2, kPhi = 3, kTheta = 4, kPsi = 5;
inline constexpr int kU = 6, kV = 7, kW = 8, kP = 9, kQ = 10, kR = 11;
inline constexpr int kDeltaR = 12, kDeltaS = 13, kRpm = 14;
inline constexpr int kStateSize = 15;

// Number of cross-flow strips: x_k = -L/2 + k L/20, k = 0..20, end points
// included, each with the full weight L/20 (§6.5).
inline constexpr int kCrossflowStrips = 21;

// The primary constants of the model (§1, §2, §5, §6). Everything else (mass,
// inertias, Lamb k-factors, matrices, coefficient products) is derived from
// these in Remus100Derived. The defaults are the spec's model; the fields are
// here to name every constant, not to be tuned.
struct Remus100Parameters {
  // Environment.
  double rho = 1026.0;    // water density, kg/m^3
  double gravity = 9.81;  // m/s^2

  // Hull: a uniform prolate spheroid filled with water (neutrally buoyant).
  double length = 1.6;     // L, m
  double diameter = 0.19;  // d, m
  Vector3d r_bg{0.0, 0.0, 0.02};  // CO -> CG in {b}, m (CG below the CO)
  Vector3d r_bb{0.0, 0.0, 0.0};   // CO -> CB in {b}, m
  double axial_drag_coefficient = 0.42;  // C_d on the frontal area pi b^2 (Allen et al. 2000)
  double roll_added_inertia_ratio = 0.3;  // r44: A44 = r44 I_x

  // Linear damping (§5); T_heave = T_sway.
  double t_surge = 20.0;    // s
  double t_sway = 20.0;     // s
  double zeta_roll = 0.3;   // -
  double zeta_pitch = 0.8;  // -
  double t_yaw = 1.0;       // s

  // Propeller (§6.1): linearized Wageningen B-series.
  double prop_diameter = 0.14;         // D_p, m (5.5 in)
  double thrust_deduction = 0.1;       // t: X = (1 - t) X_prop
  double advance_speed_ratio = 0.944;  // V_a = 0.944 U, U the GROUND speed
  double j_max = 0.6632;               // advance ratio at K_Tmax, K_Qmax
  double kt0 = 0.4566, kq0 = 0.0700;   // K_T, K_Q at J = 0
  double kt_max = 0.1798, kq_max = 0.0312;  // K_T, K_Q at J_max
  double roll_torque_factor = 0.1;     // K = K_prop / 10 (matches experiments, per the source)

  // Fins (§6.2): two rudder fins and two stern-plane fins, at x = -L/2.
  double fin_area = 0.00665;         // single fin, m^2
  double rudder_lift_slope = 0.5;    // C_L,delta_r, 1/rad
  double stern_lift_slope = 0.7;     // C_L,delta_s, 1/rad

  // Hull lift (§6.4): low-aspect-ratio wing of span d and area S = 0.7 L d.
  double planform_area_factor = 0.7;  // S = 0.7 L d
  double oswald_efficiency = 0.7;     // e_o

  // Cross-flow (§6.5): Hoerner's 2-D drag curve, linearly interpolated at
  // B/(2T) = d/(2d) = 0.5 between these two tabulated points.
  double hoerner_ratio_lo = 0.4933, hoerner_cd_lo = 1.2108;
  double hoerner_ratio_hi = 0.5585, hoerner_cd_hi = 1.0836;

  // Actuators (§1): first-order lags, saturation on the state, no rate limits.
  double rudder_max = floe::core::deg_to_rad(15.0);  // rad
  double stern_max = floe::core::deg_to_rad(15.0);   // rad
  double rpm_max = 1525.0;                          // rpm (symmetric: reverse down to -1525)
  double fin_time_constant = 0.1;                   // T_delta, s
  double prop_time_constant = 1.0;                  // T_n, s (0.1 s before PVS commit 7e1db8e)
};

// Ocean current: horizontal, constant and irrotational (§1).
struct OceanCurrent {
  double speed = 0.0;      // V_c, m/s
  double direction = 0.0;  // beta_c, rad, NED direction it flows toward (0: north)
};

// Quantities derived from Remus100Parameters (computed in code; the spec's
// printed numbers are for the tests).
struct Remus100Derived {
  double a = 0, b = 0;        // spheroid semi-axes L/2, d/2, m
  double mass = 0;            // (4/3) pi rho a b^2, kg
  double ix = 0, iy = 0, iz = 0;  // inertias about the CG, kg m^2
  double weight = 0, buoyancy = 0;  // W = m g, B = W, N
  double eccentricity = 0, alpha0 = 0, beta0 = 0;  // Lamb's spheroid integrals
  double k1 = 0, k2 = 0, k_prime = 0;              // Lamb's k-factors
  Matrix6d m_rb = Matrix6d::Zero();   // rigid-body mass at the CO
  Matrix6d m_a = Matrix6d::Zero();    // added mass (diagonal)
  Matrix6d m = Matrix6d::Zero();      // M = M_RB + M_A
  Matrix6d m_inv = Matrix6d::Zero();  // M^-1
  double omega_roll = 0, omega_pitch = 0;  // rad/s
  Vector6d damping_constant = Vector6d::Zero();  // D before the exp(-3 U_r) factor (§5)
  double rho_dp4 = 0, rho_dp5 = 0;  // rho D_p^4, rho D_p^5
  double kt_slope = 0, kq_slope = 0;  // (K_max - K_0) / J_max
  double rudder_area = 0, stern_area = 0;  // 2 S_fin, m^2
  double x_rudder = 0, x_stern = 0;        // fin x-positions = -a, m
  double rudder_coeff = 0, stern_coeff = 0;  // 0.5 rho A C_L,delta, kg/m (per rad)
  double planform_area = 0;   // S, m^2
  double cd0 = 0;             // C_d pi b^2 / S
  double aspect_ratio = 0;    // d^2 / S
  double cl_alpha = 0;        // 1/rad
  double induced_drag_factor = 0;  // 1 / (pi e_o AR)
  double half_rho_s = 0;      // 0.5 rho S, kg/m
  double crossflow_cd2d = 0;  // Hoerner C_d at B/(2T)
  double crossflow_coeff = 0;  // 0.5 rho T C_d,2D dx, kg/m^2
  std::array<double, kCrossflowStrips> strip_x{};  // strip positions x_k, m
};

// Computes every derived quantity from the primary constants.
Remus100Derived derive(const Remus100Parameters& p);

// Skew matrix S(l): S(l) x = l x x.
Matrix3d skew(const Vector3d& l);
// Fossen's C(M, nu) (§4.1): C = [0, -S(d1); -S(d1), -S(d2)] with
// [d1; d2] = sym(M) nu. Skew-symmetric, so nu^T C nu = 0.
Matrix6d coriolis_from_mass(const Matrix6d& m, const Vector6d& nu);
// R_zyx(phi, theta, psi): body -> NED rotation.
Matrix3d rotation_zyx(double phi, double theta, double psi);
// T(phi, theta): [phi' theta' psi'] = T [p q r]; singular at theta = +-90 deg.
Matrix3d euler_rate_matrix(double phi, double theta);

class Remus100 {
 public:
  explicit Remus100(Remus100Parameters params = {}, OceanCurrent current = {});

  const Remus100Parameters& parameters() const { return params_; }
  const OceanCurrent& current() const { return current_; }
  const Remus100Derived& derived() const { return d_; }

  // Full 15-state derivative dx/dt for the actuator command cmd (rad, rad,
  // rpm, used as given: clamp_command() is the caller's business). No heap
  // allocation; safe to call concurrently.
  VehicleState derivative(const VehicleState& x, const floe::core::ActuatorCommand& cmd) const;
  // Same on raw arrays of 15 doubles (x and xdot must not alias).
  void derivative(const double* x, const floe::core::ActuatorCommand& cmd, double* xdot) const;

  // Forward-difference Jacobian d(xdot)/dx at x (fx = derivative(x, cmd)),
  // with increment inc[j] on state j, into a column-major 15x15 array. The
  // right-hand side does not depend on the position (x, y, z): those columns
  // are exactly zero and cost no evaluation (12 right-hand sides, not 15).
  void forward_difference_jacobian(const double* x, const floe::core::ActuatorCommand& cmd, const double* fx,
                                   const double* inc, double* jac) const;

  // Command limited to the actuator limits. With |command| <= limit and the
  // state inside the limits the lag never reaches the limit, so the state
  // saturation never fires; a continuous-time integration should clamp the
  // command (§1) - otherwise a state beyond the limit drifts away linearly.
  floe::core::ActuatorCommand clamp_command(const floe::core::ActuatorCommand& cmd) const;
  // Effective actuator values [delta_r, delta_s, n] = clamp of the state (§1).
  Vector3d effective_actuators(const Vector3d& a) const;

  // ---- the terms of nu' (exposed for the identity tests) ----
  const Matrix6d& mass_matrix() const { return d_.m; }
  const Matrix6d& mass_matrix_inverse() const { return d_.m_inv; }
  const Matrix6d& rigid_body_mass_matrix() const { return d_.m_rb; }
  const Matrix6d& added_mass_matrix() const { return d_.m_a; }
  // Current velocity in {b} at heading psi: [u_c, v_c, 0, 0, 0, 0], m/s.
  Vector6d current_velocity(double psi) const;
  Matrix6d coriolis_rigid_body(const Vector6d& nu_r) const;
  // C_A(nu_r) with (5,1), (1,5), (5,3), (3,5), (6,1), (1,6), (6,2), (2,6) zeroed (1-based).
  Matrix6d coriolis_added_mass(const Vector6d& nu_r) const;
  // (C_RB(nu_r) + C_A(nu_r)) nu_r by cross products (the hot path's form).
  Vector6d coriolis_force(const Vector6d& nu_r) const;
  // D(U_r): diagonal; surge and sway scaled by exp(-3 U_r).
  Matrix6d damping(const Vector6d& nu_r) const;
  // g(eta) (§6.6), N and N m.
  Vector6d restoring(const Vector6d& eta) const;
  // Restoring potential energy V(phi, theta) with grad-consistent power
  // nu^T g = dV/dt, J (zero at upright): (z_g W - z_b B)(1 - cos phi cos theta)
  // for the model's x_g = y_g = x_b = y_b = 0 and W = B.
  double restoring_potential(const Vector6d& eta) const;
  // Propeller + fins tau (§6.1-6.3): ground_speed = U = |(u, v, w)| (m/s)
  // sets the propeller advance speed, nu_r the fin inflow speeds, a_eff the
  // effective actuators [delta_r, delta_s, n] (rad, rad, rpm).
  Vector6d control_force(double ground_speed, const Vector6d& nu_r, const Vector3d& a_eff) const;
  // Propeller thrust X_prop (N) and torque K_prop (N m) at effective rpm n.
  void propeller(double rpm, double ground_speed, double& thrust, double& torque) const;
  // Hull lift and drag in {b} (§6.4).
  Vector6d lift_drag(const Vector6d& nu_r) const;
  // Cross-flow drag, sway and yaw only (§6.5).
  Vector6d crossflow_drag(const Vector6d& nu_r) const;

 private:
  Remus100Parameters params_;
  OceanCurrent current_;
  Vector6d restoring(double sphi, double cphi, double sth, double cth) const;

  Remus100Derived d_;
  double cos_beta_c_ = 1.0, sin_beta_c_ = 0.0;
  // Blocks of sym(M_RB) and sym(M_A) for C(M, nu) nu = [nu2 x d1; nu1 x d1 + nu2 x d2].
  Matrix3d rb11_, rb12_, rb21_, rb22_, a11_, a12_, a21_, a22_;
};

}  // namespace floe::vehicle
