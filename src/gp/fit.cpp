// Hyperparameter learning by maximum marginal likelihood (see fit.hpp).
#include "floe/gp/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <vector>

#include "linalg.hpp"

namespace floe::gp {

namespace {

struct Problem {
  const PriorMean* prior;
  const NumericsOptions* numerics;
  const Eigen::Matrix3Xd* X;
  const Eigen::VectorXd* y;
  Hyperparameters base;  // sigma_n when not learned
  bool learn_noise;
  int evaluations = 0;

  Hyperparameters decode(const std::vector<double>& t) const {
    Hyperparameters h = base;
    h.signal_std = std::exp(t[0]);
    for (int a = 0; a < 3; ++a) h.lengthscales[a] = std::exp(t[1 + a]);
    if (learn_noise) h.noise_std = std::exp(t[4]);
    return h;
  }
};

double objective(const std::vector<double>& t, std::vector<double>& grad, void* data) {
  auto* p = static_cast<Problem*>(data);
  ++p->evaluations;
  Eigen::Matrix<double, 5, 1> g;
  const double v = log_marginal_likelihood(p->decode(t), *p->prior, *p->numerics, *p->X, *p->y, grad.empty() ? nullptr : &g);
  if (!std::isfinite(v)) {
    std::fill(grad.begin(), grad.end(), 0.0);
    return -1e300;  // NLopt's line search backs off
  }
  for (std::size_t j = 0; j < grad.size(); ++j) grad[j] = g[static_cast<Eigen::Index>(j)];
  return v;
}

}  // namespace

double log_marginal_likelihood(const Hyperparameters& hyper, const PriorMean& prior, const NumericsOptions& numerics,
                               const Eigen::Matrix3Xd& X, const Eigen::VectorXd& y,
                               Eigen::Matrix<double, 5, 1>* gradient) {
  const auto n = static_cast<std::size_t>(X.cols());
  const double s2 = hyper.signal_std * hyper.signal_std;
  const double sn2 = hyper.noise_std * hyper.noise_std;
  const bool jittered = numerics.jitter_ratio * s2 > sn2;
  const double diag = jittered ? numerics.jitter_ratio * s2 : sn2;  // sigma_n^2 + jitter
  const Eigen::Vector3d inv_l2 = hyper.lengthscales.array().square().inverse().matrix();
  const std::size_t ld = (n + 7) / 8 * 8;

  // C (strict lower triangle, row-major), kept for the gradient; L separately.
  std::vector<double> C(n * ld), L(n * ld);
  for (std::size_t i = 0; i < n; ++i) {
    double* ci = C.data() + i * ld;
    for (std::size_t j = 0; j < i; ++j) {
      const Eigen::Vector3d d = X.col(static_cast<Eigen::Index>(i)) - X.col(static_cast<Eigen::Index>(j));
      ci[j] = -0.5 * d.cwiseProduct(d).dot(inv_l2);
    }
    detail::exp_scaled(ci, i, s2);
    ci[i] = s2;
    std::copy(ci, ci + i + 1, L.data() + i * ld);
    L[i * ld + i] += diag;
  }
  std::vector<double> work;
  double min_pivot = 0.0;
  if (!detail::cholesky(L.data(), ld, n, work, min_pivot)) return -std::numeric_limits<double>::infinity();

  std::vector<double> alpha(n);
  for (std::size_t i = 0; i < n; ++i) alpha[i] = y[static_cast<Eigen::Index>(i)] - prior.value_at(X.col(static_cast<Eigen::Index>(i)));
  double logdet_half = 0.0;
  for (std::size_t i = 0; i < n; ++i) logdet_half += std::log(L[i * ld + i]);
  const std::vector<double> r = alpha;
  detail::forward_solve_vector(L.data(), ld, n, alpha.data());
  detail::backward_solve_vector(L.data(), ld, n, alpha.data());
  double fit = 0.0;
  for (std::size_t i = 0; i < n; ++i) fit += r[i] * alpha[i];
  const double value = -0.5 * fit - logdet_half - 0.5 * static_cast<double>(n) * std::log(2.0 * M_PI);
  if (!std::isfinite(value)) return -std::numeric_limits<double>::infinity();
  if (!gradient) return value;

  std::vector<double> Kinv(n * ld);
  detail::spd_inverse(L.data(), ld, n, Kinv.data(), ld);
  // g_j = 1/2 sum_ab Q_ab dK_ab/dtheta_j, Q = alpha alpha^T - K^-1; off-diagonal pairs twice.
  double g_sig = 0, g_l[3] = {0, 0, 0}, trace_q = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* ci = C.data() + i * ld;
    const double* ki = Kinv.data() + i * ld;
    const double qd = alpha[i] * alpha[i] - ki[i];
    trace_q += qd;
    g_sig += qd * s2;  // 1/2 * 2 C_ii
    const double xi0 = X(0, static_cast<Eigen::Index>(i)), xi1 = X(1, static_cast<Eigen::Index>(i)),
                 xi2 = X(2, static_cast<Eigen::Index>(i));
    double gs = 0, g0 = 0, g1 = 0, g2 = 0;
    for (std::size_t j = 0; j < i; ++j) {
      const double qc = (alpha[i] * alpha[j] - ki[j]) * ci[j];
      gs += qc;
      const double d0 = xi0 - X(0, static_cast<Eigen::Index>(j)), d1 = xi1 - X(1, static_cast<Eigen::Index>(j)),
                   d2 = xi2 - X(2, static_cast<Eigen::Index>(j));
      g0 += qc * d0 * d0;
      g1 += qc * d1 * d1;
      g2 += qc * d2 * d2;
    }
    g_sig += 2.0 * gs;  // pairs twice, dC/dlog(sigma) = 2 C, times 1/2
    g_l[0] += g0 * inv_l2[0];  // pairs twice, dC/dlog(l_a) = C D_a^2 / l_a^2, times 1/2
    g_l[1] += g1 * inv_l2[1];
    g_l[2] += g2 * inv_l2[2];
  }
  (*gradient)[0] = g_sig + (jittered ? 0.5 * trace_q * 2.0 * diag : 0.0);
  for (int a = 0; a < 3; ++a) (*gradient)[1 + a] = g_l[a];
  (*gradient)[4] = jittered ? 0.0 : 0.5 * trace_q * 2.0 * sn2;
  return value;
}

FitResult fit_hyperparameters(const Hyperparameters& start, const PriorMean& prior, const NumericsOptions& numerics,
                              const Eigen::Matrix3Xd& X, const Eigen::VectorXd& y, const FitOptions& options) {
  const unsigned dim = options.learn_noise ? 5 : 4;
  std::vector<double> lo(dim), hi(dim);
  lo[0] = std::log(options.bounds.signal_std[0]);
  hi[0] = std::log(options.bounds.signal_std[1]);
  for (int a = 0; a < 3; ++a) {
    lo[1 + a] = std::log(options.bounds.lengthscale[0]);
    hi[1 + a] = std::log(options.bounds.lengthscale[1]);
  }
  if (options.learn_noise) {
    lo[4] = std::log(options.bounds.noise_std[0]);
    hi[4] = std::log(options.bounds.noise_std[1]);
  }
  Problem problem{&prior, &numerics, &X, &y, start, options.learn_noise};

  std::mt19937_64 engine(options.seed);
  auto uniform = [&engine]() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };

  FitResult best;
  best.hyper = start;
  best.log_marginal_likelihood = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < std::max(1, options.starts); ++s) {
    std::vector<double> t(dim);
    if (s == 0) {
      t[0] = std::log(start.signal_std);
      for (int a = 0; a < 3; ++a) t[1 + a] = std::log(start.lengthscales[a]);
      if (options.learn_noise) t[4] = std::log(std::max(start.noise_std, 1e-300));
      for (unsigned j = 0; j < dim; ++j) t[j] = std::clamp(t[j], lo[j], hi[j]);
    } else {
      for (unsigned j = 0; j < dim; ++j) t[j] = lo[j] + (hi[j] - lo[j]) * uniform();
    }
    nlopt::opt opt(nlopt::LD_LBFGS, dim);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_max_objective(objective, &problem);
    opt.set_maxeval(options.max_evaluations);
    opt.set_xtol_rel(options.xtol_rel);
    opt.set_ftol_abs(options.ftol_abs);
    const int before = problem.evaluations;
    double f = -std::numeric_limits<double>::infinity();
    try {
      opt.optimize(t, f);
    } catch (const nlopt::roundoff_limited&) {
      // t and f hold the best point found: usable.
    } catch (const std::runtime_error&) {
      // nlopt::failure and friends: keep t if it evaluates.
      std::vector<double> none;
      f = objective(t, none, &problem);
    }
    if (std::isfinite(f) && f > -1e299 && f > best.log_marginal_likelihood) {
      best.log_marginal_likelihood = f;
      best.hyper = problem.decode(t);
      best.best_start = s;
      best.evaluations_best = problem.evaluations - before;
      best.success = true;
    }
  }
  best.iterations = problem.evaluations;
  return best;
}

FitResult fit_hyperparameters(const GaussianProcess& gp, const FitOptions& options) {
  return fit_hyperparameters(gp.hyperparameters(), gp.prior_mean(), gp.options().numerics, gp.positions(),
                             gp.values(), options);
}

}  // namespace floe::gp
