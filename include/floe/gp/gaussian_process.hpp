// Gaussian-process spatial model of the Chla field (paper Sections 2.2, 3.1).
//
// Kernel (SE-ARD), p, p' in NED metres:
//   c(p, p') = sigma^2 exp( -sum_i (p_i - p'_i)^2 / (2 l_i^2) )
// Prior mean m0(p): constant, or the paper's Gaussian (Section 4.4)
//   m0(p) = amplitude * exp( -sum_i (p_i - c_i)^2 / L_i^2 )       (no factor 2)
// Posterior, with K = [c(x_i, x_j)] + (sigma_n^2 + jitter) I = L L^T:
//   mean      m(p) = m0(p) + k(p)^T K^{-1} (y - m0(X))
//   variance  V(p) = sigma^2 - k(p)^T K^{-1} k(p)     (latent: noise excluded)
// with gradient and Hessian with respect to the query position p.
//
// THIS HEADER IS A CONTRACT between the GP library (src/gp) and the planners
// (src/planning). Extend it freely; do not change the declarations below
// without updating every user (grep the repo).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "floe/core/config.hpp"

namespace floe::gp {

struct Hyperparameters {
  double signal_std = 0.175;                               // sigma (mg/m^3)
  Eigen::Vector3d lengthscales{125.0, 125.0, 6.3};         // l_x, l_y, l_z (m)
  double noise_std = 0.001;                                // sigma_n (mg/m^3)
};

struct PriorMean {
  enum class Kind { Constant, Gaussian };
  Kind kind = Kind::Constant;
  double value = 0.0;                                      // Constant: m0 = value
  double amplitude = 1.0;                                  // Gaussian
  Eigen::Vector3d center{150.0, 150.0, 10.0};              // Gaussian (m)
  Eigen::Vector3d lengthscales{125.0, 125.0, 6.3};         // Gaussian L_i (m)

  double value_at(const Eigen::Vector3d& p) const;
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  Eigen::Matrix3d hessian(const Eigen::Vector3d& p) const;
};

enum class Derivatives { None, Gradient, Hessian };

struct PointPrediction {
  double mean = 0.0;                                       // m(p), prior included
  double variance = 0.0;                                   // V(p) >= 0, noise excluded
  Eigen::Vector3d mean_gradient = Eigen::Vector3d::Zero();      // dm/dp   (Gradient, Hessian)
  Eigen::Vector3d variance_gradient = Eigen::Vector3d::Zero();  // dV/dp   (Gradient, Hessian)
  Eigen::Matrix3d mean_hessian = Eigen::Matrix3d::Zero();       // d2m/dp2 (Hessian)
  Eigen::Matrix3d variance_hessian = Eigen::Matrix3d::Zero();   // d2V/dp2 (Hessian)
};

class GaussianProcess {
 public:
  GaussianProcess();  // default hyperparameters, constant zero prior, no data
  GaussianProcess(const Hyperparameters& hyper, const PriorMean& prior);

  const Hyperparameters& hyperparameters() const;
  const PriorMean& prior_mean() const;
  std::size_t size() const;                                // number of samples n

  // Adds one sample (rank-one append of the Cholesky factor, O(n^2)).
  void add_sample(const Eigen::Vector3d& position, double value);

  // Prediction at one point / a batch of points (columns of `points`).
  PointPrediction predict(const Eigen::Vector3d& p, Derivatives derivatives) const;
  void predict_batch(const Eigen::Matrix3Xd& points, Derivatives derivatives,
                     std::vector<PointPrediction>& out) const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;  // shared_ptr keeps the class copyable (copy-on-write in the .cpp)
};

// Reads the `gp` object of a planning-problem file (shared/spec/planning-problem.md):
//   {signal_std, lengthscales[3], noise_std, prior_mean{type: gaussian|constant, ...}, X[[x,y,z]...], y[...]}
// through a ConfigReader positioned on that object; errors (ConfigError) name
// the field, e.g. "p.json: gp.X[3]: expected a sequence of 3 finite numbers, got ...".
GaussianProcess load_gp_object(floe::core::ConfigReader reader);

}  // namespace floe::gp
