// Hyperparameter learning: maximise the log marginal likelihood (paper eq. 4)
//   log p(y | X, theta) = -1/2 r^T K^-1 r - 1/2 log det K - n/2 log(2 pi),
//   r = y - m0(X),  K = C(theta) + (sigma_n^2 + jitter) I,
// jitter = max(0, jitter_ratio sigma^2 - sigma_n^2) as in the model, over
// theta = log(sigma, l_x, l_y, l_z[, sigma_n]) within bounds, with NLopt
// (LD_LBFGS, analytic gradient
//   d/dtheta_j = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta_j), alpha = K^-1 r),
// from deterministic starts: the given hyperparameters (clamped into the
// bounds) first, then starts - 1 points drawn uniformly in the log-bounds box
// from std::mt19937_64(seed). The prior mean is fixed (not learned).
// Cost per evaluation O(n^3) (factor and inverse).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

struct FitBounds {
  Eigen::Vector2d signal_std{0.01, 10.0};    // mg/m^3
  Eigen::Vector2d lengthscale{1.0, 1000.0};  // m, every axis
  Eigen::Vector2d noise_std{1e-4, 1.0};      // mg/m^3
};

struct FitOptions {
  bool enabled = false;        // the mission keeps the paper's fixed values
  double period_s = 60.0;      // s between fits when enabled (used by the GP process)
  int starts = 4;
  std::uint64_t seed = 1;
  bool learn_noise = false;    // false: sigma_n stays at its given value
  FitBounds bounds;
  int max_evaluations = 200;   // per start
  double xtol_rel = 1e-4;      // on theta (log space): 1e-4 of log(l) ~ 0.05% of l
  double ftol_abs = 1e-6;      // on the log marginal likelihood (nats)
};

struct FitResult {
  Hyperparameters hyper;
  double log_marginal_likelihood = 0.0;
  int iterations = 0;          // objective+gradient evaluations over all starts (NLopt counts no iterations)
  int evaluations_best = 0;    // of the start that won
  int best_start = 0;
  bool success = false;        // some start returned a finite optimum
};

// Value and, when `gradient` is given, its gradient w.r.t.
// (log sigma, log l_x, log l_y, log l_z, log sigma_n). -infinity when K is
// not numerically positive definite.
double log_marginal_likelihood(const Hyperparameters& hyper, const PriorMean& prior, const NumericsOptions& numerics,
                               const Eigen::Matrix3Xd& X, const Eigen::VectorXd& y,
                               Eigen::Matrix<double, 5, 1>* gradient = nullptr);

FitResult fit_hyperparameters(const Hyperparameters& start, const PriorMean& prior, const NumericsOptions& numerics,
                              const Eigen::Matrix3Xd& X, const Eigen::VectorXd& y, const FitOptions& options);
// On the model's samples (merged samples count once).
FitResult fit_hyperparameters(const GaussianProcess& gp, const FitOptions& options);

}  // namespace floe::gp
