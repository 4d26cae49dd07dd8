#include "floe/planning/model.hpp"

#include <cmath>

namespace floe::planning {

namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// F at w = [theta, psi, u, q, r] with its Jacobian and Hessians in w.
struct StageDerivatives {
  Vec5 value;
  Mat5 jacobian;
  std::array<Mat5, 5> hessian;
};

void dynamics_in_w(const Vec5& w, bool second, StageDerivatives& d) {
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
  if (!second) return;

  for (auto& h : d.hessian) h.setZero();
  auto set = [](Mat5& h, int a, int b, double v) {
    h(a, b) = v;
    h(b, a) = v;
  };
  Mat5& hx = d.hessian[0];
  set(hx, kWTheta, kWTheta, -u * cp * ct);
  set(hx, kWTheta, kWPsi, u * sp * st);
  set(hx, kWTheta, kWU, -cp * st);
  set(hx, kWPsi, kWPsi, -u * cp * ct);
  set(hx, kWPsi, kWU, -sp * ct);
  Mat5& hy = d.hessian[1];
  set(hy, kWTheta, kWTheta, -u * sp * ct);
  set(hy, kWTheta, kWPsi, -u * cp * st);
  set(hy, kWTheta, kWU, -sp * st);
  set(hy, kWPsi, kWPsi, -u * sp * ct);
  set(hy, kWPsi, kWU, cp * ct);
  Mat5& hz = d.hessian[2];
  set(hz, kWTheta, kWTheta, u * st);
  set(hz, kWTheta, kWU, -ct);
  // theta' = q is linear: hessian[3] stays zero.
  Mat5& hpsi = d.hessian[4];
  // d/dtheta (r sin/cos^2) = r (cos^2 + 2 sin^2) / cos^3
  set(hpsi, kWTheta, kWTheta, r * (ct * ct + 2.0 * st * st) * sec * sec * sec);
  set(hpsi, kWTheta, kWR, st * sec * sec);
}

// sum_m mu_m d2F_m/dw2 at w, from the closed forms of dynamics_in_w.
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
  // Stage derivative k_{i-1} (value, d/dw, d2/dw2) carried into stage i.
  Vec5 k_prev = Vec5::Zero();
  Mat5 dk_prev = Mat5::Zero();
  std::array<Mat5, 5> d2k_prev, d2sum;  // second order only
  if (second)
    for (int m = 0; m < 5; ++m) d2k_prev[m].setZero(), d2sum[m].setZero();

  State sum = State::Zero();
  Mat5 dsum = Mat5::Zero();

  StageDerivatives st;
  for (int i = 0; i < 4; ++i) {
    const double a = offset[i];
    // w_i = w0 + a * [k_theta, k_psi, 0, 0, 0] of the previous stage.
    Vec5 wi = w0;
    wi[kWTheta] += a * k_prev[3];
    wi[kWPsi] += a * k_prev[4];
    Rk4Stages& stage = out.stages;
    stage.point[i] = wi;
    stage.alpha[i] = a * dk_prev.row(3);
    stage.beta[i] = a * dk_prev.row(4);
    Mat5 dwi = Mat5::Identity();
    dwi.row(kWTheta) += stage.alpha[i];
    dwi.row(kWPsi) += stage.beta[i];

    dynamics_in_w(wi, second, st);
    stage.dynamics_jacobian[i] = st.jacobian;
    const Mat5 dk = st.jacobian * dwi;
    std::array<Mat5, 5> d2k{};
    if (second) {
      // dwi = I + e_theta alpha^T + e_psi beta^T, so dwi^T H dwi is H plus four
      // outer products (cheaper than two dense 5x5 products).
      const Eigen::Matrix<double, 1, 5> alpha = a * dk_prev.row(3), beta = a * dk_prev.row(4);
      for (int m = 0; m < 5; ++m) {
        if (m == 3) {  // theta' = q: linear, and so is its stage point theta_i
          d2k[m].setZero();
          continue;
        }
        const Mat5& H = st.hessian[m];
        Mat5 M = H;
        if (a != 0.0) {
          M.noalias() += H.col(kWTheta) * alpha + H.col(kWPsi) * beta;
          Mat5 R = M;
          R.noalias() += alpha.transpose() * M.row(kWTheta) + beta.transpose() * M.row(kWPsi);
          // Curvature of the stage point itself: theta_i is linear in w, psi_i is not.
          R += (st.jacobian(m, kWPsi) * a) * d2k_prev[4];
          d2k[m] = R;
        } else {
          d2k[m] = M;
        }
      }
    }

    sum += kWeight[i] * st.value;
    dsum += kWeight[i] * dk;
    if (second)
      for (int m = 0; m < 5; ++m) d2sum[m] += kWeight[i] * d2k[m];

    k_prev = st.value;
    dk_prev = dk;
    if (second) d2k_prev = d2k;
  }

  const double c = dt / 6.0;
  out.value = eta + c * sum;
  out.jacobian_w = c * dsum;
  out.jacobian_w(3, kWTheta) += 1.0;
  out.jacobian_w(4, kWPsi) += 1.0;
  if (second)
    for (int m = 0; m < 5; ++m) out.hessian_w[m] = c * d2sum[m];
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
