// The planners' low-fidelity vehicle model (paper Section 3.2,
// shared/spec/planning-problem.md "The model the planners share").
//
// State  eta = [x, y, z, theta, psi]: NED position (m; z = depth, down) and
//        pitch, yaw (rad); roll held at zero, sway and heave not modelled.
// Input  nu  = [u, q, r]: surge speed (m/s), pitch rate and yaw rate (rad/s).
//
//   x'     = u cos(psi) cos(theta)
//   y'     = u sin(psi) cos(theta)
//   z'     = -u sin(theta)
//   theta' = q
//   psi'   = r / cos(theta)
//
// eta_{k+1} = f(eta_k, nu_k, dt) is ONE classical Runge-Kutta 4 step with the
// input held over the step:
//   k1 = F(eta), k2 = F(eta + dt/2 k1), k3 = F(eta + dt/2 k2), k4 = F(eta + dt k3)
//   f  = eta + dt/6 (k1 + 2 k2 + 2 k3 + k4).
//
// Structure used by the derivatives: F does not depend on x, y, z, so f is
// the identity in the position plus a function of w = [theta, psi, u, q, r]
// only. The first and second derivatives are therefore stated with respect
// to w (5 variables); d f / d(x, y, z) = [I3; 0] and every second derivative
// involving x, y or z is zero.
#pragma once

#include <Eigen/Core>
#include <array>

namespace floe::planning {

using State = Eigen::Matrix<double, 5, 1>;            // [x, y, z, theta, psi]
using Input = Eigen::Vector3d;                        // [u, q, r]
using StateMatrix = Eigen::Matrix<double, 5, Eigen::Dynamic>;  // columns eta_1 .. eta_N
using InputMatrix = Eigen::Matrix<double, 3, Eigen::Dynamic>;  // columns nu_0 .. nu_{N-1}

// Indices into w = [theta, psi, u, q, r], the variables f depends on nonlinearly.
enum ReducedIndex { kWTheta = 0, kWPsi = 1, kWU = 2, kWQ = 3, kWR = 4 };

// The continuous model F(eta, nu) (units of eta per second).
State planner_dynamics(const State& eta, const Input& nu);

// One RK4 step f(eta, nu, dt).
State rk4_step(const State& eta, const Input& nu, double dt);

// The four stages of one step as the first-order pass sees them: the stage
// points w_i, dF/dw at w_i, and dw_i/dw = I + e_theta alpha_i^T + e_psi beta_i^T.
struct Rk4Stages {
  std::array<Eigen::Matrix<double, 5, 1>, 4> point{};
  std::array<Eigen::Matrix<double, 5, 5>, 4> dynamics_jacobian{};
  std::array<Eigen::Matrix<double, 1, 5>, 4> alpha{}, beta{};
};

struct Rk4Derivatives {
  State value = State::Zero();                                 // f(eta, nu, dt)
  Eigen::Matrix<double, 5, 5> jacobian_w = Eigen::Matrix<double, 5, 5>::Zero();  // d f_i / d w_j
  std::array<Eigen::Matrix<double, 5, 5>, 5> hessian_w{};      // [i](a, b) = d2 f_i / d w_a d w_b (symmetric)
  Rk4Stages stages;                                            // for rk4_weighted_hessian
};

// f and its first derivatives with respect to w = [theta, psi, u, q, r]
// (forward-mode chain rule through the four stages, exact to rounding), and
// the stages. `second`: also the five Hessians, each an rk4_weighted_hessian
// with a unit weight (tests and tools; the NLP asks the weighted one);
// `second` = false leaves them untouched.
void rk4_step_derivatives(const State& eta, const Input& nu, double dt, bool second, Rk4Derivatives& out);

// H = sum_i weights_i d2 f_i / dw2 (5x5, symmetric), the curvature a defect
// row's multipliers put on the Lagrangian, without forming the five Hessians:
// a forward pass through the four stages (their points w_i and dw_i/dw), a
// reverse pass for the total adjoint kbar_i of each stage derivative k_i, then
//   H = sum_i (dw_i/dw)^T [sum_m kbar_i,m  d2F_m(w_i)] (dw_i/dw),
// the second-order chain rule (every other node of the step is affine).
void rk4_weighted_hessian(const State& eta, const Input& nu, double dt, const State& weights,
                          Eigen::Matrix<double, 5, 5>& hessian);
// Same, from the stages a first-order rk4_step_derivatives(eta, nu, dt) stored
// (no forward pass; the same bits).
void rk4_weighted_hessian(const Rk4Derivatives& derivatives, double dt, const State& weights,
                          Eigen::Matrix<double, 5, 5>& hessian);

// eta_1 .. eta_N from eta_0 = `initial` under inputs nu_0 .. nu_{N-1}.
StateMatrix rollout(const State& initial, const InputMatrix& inputs, double dt);

}  // namespace floe::planning
