#include "floe/planning/model.hpp"

#include <cmath>

namespace floe::planning {

namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// F at w = [theta, psi, u, q, r] with its Jacobian in w.
struct StageDerivatives {
  Vec5 value;
  Mat5 jacobian;
};

void dynamics_in_w(const Vec5& w, StageDerivatives& d) {
  const double th = w[kWTheta], ps = w[kWPsi], u = w[kWU], q = w[kWQ], r = w[kWR];
  const double ct = std::cos(th), st = std::sin(th), cp = std::cos(ps), sp = std::sin(ps);
  const double sec = 1.0 / ct;
  d.value << u * cp * ct, u * sp * ct, -u * st, q, r * sec;

  d.jacobian.setZero();
  d.jacobian(0, kWTheta) = -u * cp * st;
  d.jacobian(0, kWPsi) = -u * sp * ct;
  d.jacobian(0, kWU) = cp * ct;
  d.jacobian(1, kWTheta) = -u * sp * st;
  d.jacobian(1, kWPsi) = u * cp * ct;
  d.jacobian(1, kWU) = sp * ct;
  d.jacobian(2, kWTheta) = -u * ct;
  d.jacobian(2, kWU) = -st;
  d.jacobian(3, kWQ) = 1.0;
  d.jacobian(4, kWTheta) = r * st * sec * sec;
  d.jacobian(4, kWR) = sec;
}

// sum_m mu_m d2F_m/dw2 at w (theta' = q is linear; d/dtheta of r sin/cos^2
// is r (cos^2 + 2 sin^2) / cos^3).
Mat5 weighted_dynamics_hessian(const Vec5& w, const Vec5& mu) {
  const double th = w[kWTheta], ps = w[kWPsi], u = w[kWU], r = w[kWR];
  const double ct = std::cos(th), st = std::sin(th), cp = std::cos(ps), sp = std::sin(ps);
  const double sec = 1.0 / ct;
  // x' and y' share their structure: combine them first.
  const double xy_c = mu[0] * cp + mu[1] * sp;   // weight on u cos/sin(psi) terms
  const double xy_s = mu[1] * cp - mu[0] * sp;
  Mat5 h = Mat5::Zero();
  h(kWTheta, kWTheta) = -u * ct * xy_c + mu[2] * u * st + mu[4] * r * (ct * ct + 2.0 * st * st) * sec * sec * sec;
  h(kWTheta, kWPsi) = -u * st * xy_s;
  h(kWTheta, kWU) = -st * xy_c - mu[2] * ct;
  h(kWTheta, kWR) = mu[4] * st * sec * sec;
  h(kWPsi, kWPsi) = -u * ct * xy_c;
  h(kWPsi, kWU) = ct * xy_s;
  h(kWPsi, kWTheta) = h(kWTheta, kWPsi);
  h(kWU, kWTheta) = h(kWTheta, kWU);
  h(kWR, kWTheta) = h(kWTheta, kWR);
  h(kWU, kWPsi) = h(kWPsi, kWU);
  return h;
}

}  // namespace

State planner_dynamics(const State& eta, const Input& nu) {
  const double ct = std::cos(eta[3]);
  State d;
  d << nu[0] * std::cos(eta[4]) * ct, nu[0] * std::sin(eta[4]) * ct, -nu[0] * std::sin(eta[3]), nu[1], nu[2] / ct;
  return d;
}

State rk4_step(const State& eta, const Input& nu, double dt) {
  const State k1 = planner_dynamics(eta, nu);
  const State k2 = planner_dynamics(eta + 0.5 * dt * k1, nu);
  const State k3 = planner_dynamics(eta + 0.5 * dt * k2, nu);
  const State k4 = planner_dynamics(eta + dt * k3, nu);
  return eta + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void rk4_step_derivatives(const State& eta, const Input& nu, double dt, bool second, Rk4Derivatives& out) {
  static constexpr double kWeight[4] = {1.0, 2.0, 2.0, 1.0};
  const double offset[4] = {0.0, 0.5 * dt, 0.5 * dt, dt};

  const Vec5 w0(eta[3], eta[4], nu[0], nu[1], nu[2]);
  // Stage derivative k_{i-1} (value, d/dw) carried into stage i.
  Vec5 k_prev = Vec5::Zero();
  Mat5 dk_prev = Mat5::Zero();
  State sum = State::Zero();
  Mat5 dsum = Mat5::Zero();
  StageDerivatives st;
  Rk4Stages& stage = out.stages;
  for (int i = 0; i < 4; ++i) {
    const double a = offset[i];
    // w_i = w0 + a * [k_theta, k_psi, 0, 0, 0] of the previous stage.
    Vec5 wi = w0;
    wi[kWTheta] += a * k_prev[3];
    wi[kWPsi] += a * k_prev[4];
    stage.point[i] = wi;
    stage.alpha[i] = a * dk_prev.row(3);
    stage.beta[i] = a * dk_prev.row(4);
    Mat5 dwi = Mat5::Identity();
    dwi.row(kWTheta) += stage.alpha[i];
    dwi.row(kWPsi) += stage.beta[i];

    dynamics_in_w(wi, st);
    stage.dynamics_jacobian[i] = st.jacobian;
    const Mat5 dk = st.jacobian * dwi;
    sum += kWeight[i] * st.value;
    dsum += kWeight[i] * dk;
    k_prev = st.value;
    dk_prev = dk;
  }

  const double c = dt / 6.0;
  out.value = eta + c * sum;
  out.jacobian_w = c * dsum;
  out.jacobian_w(3, kWTheta) += 1.0;
  out.jacobian_w(4, kWPsi) += 1.0;
  if (second)  // the Hessian of component m: the curvature with unit weight on f_m
    for (int m = 0; m < 5; ++m) rk4_weighted_hessian(out, dt, State::Unit(m), out.hessian_w[static_cast<std::size_t>(m)]);
}

void rk4_weighted_hessian(const Rk4Derivatives& derivatives, double dt, const State& weights, Mat5& hessian) {
  static constexpr double kWeight[4] = {1.0, 2.0, 2.0, 1.0};
  const double offset[4] = {0.0, 0.5 * dt, 0.5 * dt, dt};
  const double c = dt / 6.0;
  const Rk4Stages& s = derivatives.stages;
  // Reverse: kbar_i = c w_i weights + (k_i feeds theta, psi of w_{i+1}).
  hessian.setZero();
  Vec5 wbar_next = Vec5::Zero();
  for (int i = 3; i >= 0; --i) {
    Vec5 kbar = (c * kWeight[i]) * weights;
    if (i < 3) {
      kbar[3] += offset[i + 1] * wbar_next[kWTheta];
      kbar[4] += offset[i + 1] * wbar_next[kWPsi];
    }
    wbar_next = s.dynamics_jacobian[i].transpose() * kbar;
    const Mat5 m = weighted_dynamics_hessian(s.point[i], kbar);
    if (i == 0) {  // dw_0/dw = I
      hessian += m;
      continue;
    }
    Mat5 n = m;
    n.noalias() += m.col(kWTheta) * s.alpha[i] + m.col(kWPsi) * s.beta[i];
    hessian += n;
    hessian.noalias() += s.alpha[i].transpose() * n.row(kWTheta) + s.beta[i].transpose() * n.row(kWPsi);
  }
}

void rk4_weighted_hessian(const State& eta, const Input& nu, double dt, const State& weights, Mat5& hessian) {
  Rk4Derivatives d;
  rk4_step_derivatives(eta, nu, dt, false, d);
  rk4_weighted_hessian(d, dt, weights, hessian);
}

StateMatrix rollout(const State& initial, const InputMatrix& inputs, double dt) {
  StateMatrix states(5, inputs.cols());
  State eta = initial;
  for (Eigen::Index k = 0; k < inputs.cols(); ++k) {
    eta = rk4_step(eta, inputs.col(k), dt);
    states.col(k) = eta;
  }
  return states;
}

}  // namespace floe::planning
