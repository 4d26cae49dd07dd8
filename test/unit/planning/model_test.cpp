// The planner model: RK4 step derivatives (first and second, w.r.t. w =
// [theta, psi, u, q, r]) against central finite differences at random points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "floe/planning/model.hpp"

namespace fp = floe::planning;

namespace {

struct Point {
  fp::State eta;
  fp::Input nu;
  double dt;
};

Point random_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Point p;
  p.eta << 150 + 100 * U(rng), 150 + 100 * U(rng), 15 + 10 * U(rng), 0.4 * U(rng), 3.0 * U(rng);
  p.nu << 2.0 + 0.5 * U(rng), 0.15 * U(rng), 0.15 * U(rng);
  p.dt = 0.2 + 1.8 * std::abs(U(rng));
  return p;
}

// f as a function of w with the positions fixed.
fp::State f_of_w(const Point& p, const Eigen::Matrix<double, 5, 1>& w) {
  fp::State eta = p.eta;
  eta[3] = w[0];
  eta[4] = w[1];
  return fp::rk4_step(eta, fp::Input(w[2], w[3], w[4]), p.dt);
}

// d f / d w (analytic) at w with the positions of p.
Eigen::Matrix<double, 5, 5> jacobian_at(const Point& p, const Eigen::Matrix<double, 5, 1>& w) {
  fp::State eta = p.eta;
  eta[3] = w[0];
  eta[4] = w[1];
  fp::Rk4Derivatives d;
  fp::rk4_step_derivatives(eta, fp::Input(w[2], w[3], w[4]), p.dt, false, d);
  return d.jacobian_w;
}

Eigen::Matrix<double, 5, 1> w_of(const Point& p) {
  Eigen::Matrix<double, 5, 1> w;
  w << p.eta[3], p.eta[4], p.nu[0], p.nu[1], p.nu[2];
  return w;
}

// Central difference along w_j (step h) of the analytic d f / d w at p.
Eigen::Matrix<double, 5, 5> jacobian_difference(const Point& p, int j, double h) {
  Eigen::Matrix<double, 5, 1> wp = w_of(p), wm = wp;
  wp[j] += h;
  wm[j] -= h;
  return (jacobian_at(p, wp) - jacobian_at(p, wm)) / (2 * h);
}

}  // namespace

TEST(PlannerModel, DynamicsMatchTheSpecEquations) {
  fp::State eta;
  eta << 1, 2, 3, 0.2, 0.7;
  const fp::Input nu(2.0, 0.1, -0.05);
  const fp::State d = fp::planner_dynamics(eta, nu);
  EXPECT_DOUBLE_EQ(d[0], 2.0 * std::cos(0.7) * std::cos(0.2));
  EXPECT_DOUBLE_EQ(d[1], 2.0 * std::sin(0.7) * std::cos(0.2));
  EXPECT_DOUBLE_EQ(d[2], -2.0 * std::sin(0.2));
  EXPECT_DOUBLE_EQ(d[3], 0.1);
  EXPECT_DOUBLE_EQ(d[4], -0.05 / std::cos(0.2));
}

TEST(PlannerModel, Rk4IsFourthOrderOnAConstantTurn) {
  // Level (theta = q = 0) turn at rate r: an exact circle of radius u / r.
  fp::State eta;
  eta << 0, 0, 10, 0, 0;
  const fp::Input nu(2.0, 0.0, 0.1);
  const auto error_after = [&](int steps) {
    const double T = 10.0, dt = T / steps;
    fp::State s = eta;
    for (int k = 0; k < steps; ++k) s = fp::rk4_step(s, nu, dt);
    const double R = 2.0 / 0.1;
    return std::hypot(s[0] - R * std::sin(0.1 * T), s[1] - R * (1 - std::cos(0.1 * T)));
  };
  const double e1 = error_after(5), e2 = error_after(10);
  EXPECT_GT(e1 / e2, 12.0);  // ~16 for a fourth-order method
  EXPECT_LT(e1 / e2, 20.0);
}

TEST(PlannerModel, Rk4DerivativesMatchCentralDifferences) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const Point p = random_point(rng);
    fp::Rk4Derivatives d;
    fp::rk4_step_derivatives(p.eta, p.nu, p.dt, true, d);
    ASSERT_LT((d.value - fp::rk4_step(p.eta, p.nu, p.dt)).norm(), 1e-12);
    const auto w = w_of(p);
    const double h = 1e-5;
    for (int j = 0; j < 5; ++j) {
      auto wp = w, wm = w;
      wp[j] += h;
      wm[j] -= h;
      const fp::State fd = (f_of_w(p, wp) - f_of_w(p, wm)) / (2 * h);
      for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(d.jacobian_w(i, j), fd[i], 1e-7 * std::max(1.0, std::abs(fd[i])))
            << "trial " << trial << " d f" << i << " / d w" << j;
      // Second derivatives: central differences of the analytic Jacobian.
      const Eigen::Matrix<double, 5, 5> fd2 = jacobian_difference(p, j, h);
      for (int i = 0; i < 5; ++i)
        for (int a = 0; a < 5; ++a)
          EXPECT_NEAR(d.hessian_w[static_cast<std::size_t>(i)](a, j), fd2(i, a), 1e-6 * std::max(1.0, std::abs(fd2(i, a))))
              << "trial " << trial << " d2 f" << i << " / d w" << a << " d w" << j;
    }
    for (int i = 0; i < 5; ++i) {
      const auto& H = d.hessian_w[static_cast<std::size_t>(i)];
      EXPECT_LT((H - H.transpose()).norm(), 1e-12);
    }
  }
}

TEST(PlannerModel, WeightedHessianIsTheContractedTensorAndItsFiniteDifference) {
  std::mt19937_64 rng(43);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const Point p = random_point(rng);
    fp::State weights;
    for (int i = 0; i < 5; ++i) weights[i] = normal(rng);
    Eigen::Matrix<double, 5, 5> h;
    fp::rk4_weighted_hessian(p.eta, p.nu, p.dt, weights, h);
    EXPECT_LT((h - h.transpose()).norm(), 1e-12 * std::max(1.0, h.norm()));

    fp::Rk4Derivatives d;
    fp::rk4_step_derivatives(p.eta, p.nu, p.dt, true, d);
    Eigen::Matrix<double, 5, 5> contracted = Eigen::Matrix<double, 5, 5>::Zero();
    for (int i = 0; i < 5; ++i) contracted += weights[i] * d.hessian_w[static_cast<std::size_t>(i)];
    EXPECT_LT((h - contracted).cwiseAbs().maxCoeff(), 1e-11 * std::max(1.0, contracted.cwiseAbs().maxCoeff()))
        << "trial " << trial;

    // Independently of the tensor: central differences of weights^T (d f / d w).
    for (int j = 0; j < 5; ++j) {
      const Eigen::Matrix<double, 1, 5> fd = weights.transpose() * jacobian_difference(p, j, 1e-5);
      for (int a = 0; a < 5; ++a)
        EXPECT_NEAR(h(a, j), fd[a], 1e-6 * std::max(1.0, std::abs(fd[a]))) << "trial " << trial << " w" << a << " w" << j;
    }
  }
}

TEST(PlannerModel, PositionEntersAsIdentity) {
  std::mt19937_64 rng(7);
  const Point p = random_point(rng);
  fp::State shifted = p.eta;
  shifted.head<3>() += Eigen::Vector3d(3.0, -2.0, 1.5);
  const fp::State a = fp::rk4_step(p.eta, p.nu, p.dt), b = fp::rk4_step(shifted, p.nu, p.dt);
  EXPECT_LT(((b - a).head<3>() - Eigen::Vector3d(3.0, -2.0, 1.5)).norm(), 1e-12);
  EXPECT_LT((b - a).tail<2>().norm(), 1e-15);
}

TEST(PlannerModel, RolloutChainsSteps) {
  fp::State eta;
  eta << 10, 20, 8, 0.05, 1.0;
  fp::InputMatrix inputs(3, 4);
  inputs << 2, 2, 2, 2, 0.1, -0.1, 0.0, 0.05, 0.02, 0.1, -0.1, 0.0;
  const fp::StateMatrix s = fp::rollout(eta, inputs, 2.0);
  fp::State e = eta;
  for (int k = 0; k < 4; ++k) {
    e = fp::rk4_step(e, inputs.col(k), 2.0);
    EXPECT_EQ((s.col(k) - e).norm(), 0.0);
  }
}
