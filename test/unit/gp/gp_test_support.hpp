// Shared helpers of the GP tests: deterministic random numbers, sample
// layouts, and an independent dense GP (Eigen LLT from scratch).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <random>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/gp/gaussian_process.hpp"
#include "../config_fixture.hpp"

namespace floe::gp::test {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Eigen::Vector3d point(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return {uniform(lo[0], hi[0]), uniform(lo[1], hi[1]), uniform(lo[2], hi[2])};
  }

 private:
  std::mt19937_64 engine_;
};

// The case study's Chla field (paper Section 4.4), mg/m^3.
inline double chla(const Eigen::Vector3d& p) {
  const double c[3][3] = {{250, 150, 12}, {150, 250, 8}, {250, 250, 10}};
  double s = 0;
  for (const auto& ci : c)
    s += std::exp(-std::pow((p[0] - ci[0]) / 75, 2) - std::pow((p[1] - ci[1]) / 75, 2) -
                  std::pow((p[2] - ci[2]) / 4, 2));
  return s;
}

// A lawnmower-ish survey: legs along y, 10 m between samples (2 m/s, 5 s),
// depth oscillating between 6 and 20 m.
inline std::vector<Eigen::Vector3d> lawnmower(std::size_t n, double spacing = 10.0) {
  std::vector<Eigen::Vector3d> out;
  double x = 20, y = 20, dir = 1;
  double s = 0;
  while (out.size() < n) {
    out.emplace_back(x, y, 13.0 + 7.0 * std::sin(s / 40.0));
    s += spacing;
    y += dir * spacing;
    if (y > 280 || y < 20) {
      y -= dir * spacing;
      dir = -dir;
      x += 30;
      if (x > 280) x = 20;
    }
  }
  return out;
}

// The one-line ConfigError message `f` throws ("no error" when none).
using floe::test::config_error;

inline Hyperparameters hyperparameters(double signal_std, const Eigen::Vector3d& lengthscales, double noise_std) {
  Hyperparameters h;
  h.signal_std = signal_std;
  h.lengthscales = lengthscales;
  h.noise_std = noise_std;
  return h;
}

inline PriorMean paper_prior() {
  PriorMean p;
  p.kind = PriorMean::Kind::Gaussian;
  return p;
}

// Dense GP solved from scratch with diagonal `diag` (sigma_n^2 + jitter).
struct DenseGp {
  Hyperparameters hyper;
  PriorMean prior;
  Eigen::MatrixXd X;  // 3 x n
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd alpha;

  DenseGp(const Hyperparameters& h, const PriorMean& pm, const Eigen::Matrix3Xd& Xin, const Eigen::VectorXd& y,
          double diag)
      : hyper(h), prior(pm), X(Xin) {
    const Eigen::Index n = X.cols();
    Eigen::MatrixXd K(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) K(i, j) = se_ard_kernel(hyper, X.col(i), X.col(j));
    K.diagonal().array() += diag;
    llt.compute(K);
    Eigen::VectorXd r(n);
    for (Eigen::Index i = 0; i < n; ++i) r[i] = y[i] - prior.value_at(X.col(i));
    alpha = llt.solve(r);
  }
  Eigen::VectorXd kvec(const Eigen::Vector3d& p) const {
    Eigen::VectorXd k(X.cols());
    for (Eigen::Index i = 0; i < X.cols(); ++i) k[i] = se_ard_kernel(hyper, X.col(i), p);
    return k;
  }
  double mean(const Eigen::Vector3d& p) const { return prior.value_at(p) + kvec(p).dot(alpha); }
  double variance(const Eigen::Vector3d& p) const {
    const Eigen::VectorXd k = kvec(p);
    return hyper.signal_std * hyper.signal_std - k.dot(llt.solve(k));
  }
};

}  // namespace floe::gp::test
