// Log marginal likelihood, its gradient, and the hyperparameter fit.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/gp/fit.hpp"
#include "gp_test_support.hpp"

namespace floe::gp {
namespace {

using test::Rng;

struct Data {
  Eigen::Matrix3Xd X;
  Eigen::VectorXd y;
};

// n points uniform in [0,300]^2 x [0,30], y drawn from the GP itself (zero
// mean + `prior`), plus noise.
Data draw_from_gp(const Hyperparameters& h, const PriorMean& prior, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  Data d;
  d.X.resize(3, static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < d.X.cols(); ++i) d.X.col(i) = rng.point({0, 0, 0}, {300, 300, 30});
  Hyperparameters noiseless = h;
  noiseless.noise_std = 0;
  const test::DenseGp dense(noiseless, PriorMean{}, d.X, Eigen::VectorXd::Zero(d.X.cols()),
                            1e-10 * h.signal_std * h.signal_std);
  Eigen::VectorXd z(d.X.cols());
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = rng.normal();
  const Eigen::MatrixXd L = dense.llt.matrixL();
  d.y = L * z;
  for (Eigen::Index i = 0; i < z.size(); ++i) d.y[i] += prior.value_at(d.X.col(i)) + h.noise_std * rng.normal();
  return d;
}

TEST(GpFit, LogMarginalLikelihoodMatchesTheModelAndDense) {
  Hyperparameters h;
  h.signal_std = 0.7;
  h.lengthscales = {50, 80, 5};
  h.noise_std = 0.05;
  const PriorMean prior = test::paper_prior();
  const Data d = draw_from_gp(h, prior, 150, 3);
  const double v = log_marginal_likelihood(h, prior, NumericsOptions{}, d.X, d.y);
  // The incremental model's value.
  GaussianProcess gp(h, prior);
  for (Eigen::Index i = 0; i < d.X.cols(); ++i) gp.add(static_cast<std::uint64_t>(i), d.X.col(i), d.y[i]);
  EXPECT_NEAR(v, gp.log_marginal_likelihood(), 1e-9 * std::abs(v));
  // Direct: -1/2 r^T K^-1 r - 1/2 log det K - n/2 log 2 pi, through an LU determinant.
  Eigen::MatrixXd K(d.X.cols(), d.X.cols());
  for (Eigen::Index i = 0; i < K.rows(); ++i)
    for (Eigen::Index j = 0; j < K.cols(); ++j) K(i, j) = se_ard_kernel(h, d.X.col(i), d.X.col(j));
  K.diagonal().array() += h.noise_std * h.noise_std;
  Eigen::VectorXd r(K.rows());
  for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = d.y[i] - prior.value_at(d.X.col(i));
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(K);
  const double logdet = lu.matrixLU().diagonal().array().abs().log().sum();
  const double direct = -0.5 * r.dot(lu.solve(r)) - 0.5 * logdet - 0.5 * static_cast<double>(r.size()) * std::log(2 * M_PI);
  EXPECT_NEAR(v, direct, 1e-8 * std::abs(direct));
}

TEST(GpFit, GradientMatchesCentralDifferences) {
  for (double noise : {0.05, 1e-6}) {  // 1e-6: the jitter floor is active (diag = 1e-8 sigma^2 > sigma_n^2)?
    Hyperparameters h;
    h.signal_std = 0.7;
    h.lengthscales = {50, 80, 5};
    h.noise_std = noise;
    const PriorMean prior = test::paper_prior();
    Data d = draw_from_gp(h, prior, 120, 4);
    Hyperparameters at = h;  // away from the optimum
    at.signal_std = 0.5;
    at.lengthscales = {70, 60, 4};
    NumericsOptions num;
    if (noise < 1e-3) num.jitter_ratio = 1e-4;  // makes the jittered branch active
    Eigen::Matrix<double, 5, 1> g;
    const double v = log_marginal_likelihood(at, prior, num, d.X, d.y, &g);
    ASSERT_TRUE(std::isfinite(v));
    auto with = [&](int j, double dt) {
      Hyperparameters q = at;
      if (j == 0) q.signal_std *= std::exp(dt);
      if (j >= 1 && j <= 3) q.lengthscales[j - 1] *= std::exp(dt);
      if (j == 4) q.noise_std *= std::exp(dt);
      return log_marginal_likelihood(q, prior, num, d.X, d.y);
    };
    for (int j = 0; j < 5; ++j) {
      const double h_t = 1e-5;
      const double fd = (with(j, h_t) - with(j, -h_t)) / (2 * h_t);
      EXPECT_NEAR(g[j], fd, 1e-5 * (std::abs(fd) + 1.0)) << "noise " << noise << " parameter " << j;
    }
  }
}

// Lengthscales recovered from 400 samples of a GP with known hyperparameters:
// the MLE's spread at this n is a few percent, so 15% is real but fair.
TEST(GpFit, RecoversKnownLengthscales) {
  Hyperparameters truth;
  truth.signal_std = 1.0;
  truth.lengthscales = {60, 90, 6};
  truth.noise_std = 0.05;
  const PriorMean prior;  // constant 0
  const Data d = draw_from_gp(truth, prior, 400, 2024);
  Hyperparameters start;
  start.signal_std = 0.3;
  start.lengthscales = {150, 150, 15};
  start.noise_std = truth.noise_std;  // known noise
  FitOptions opt;
  opt.starts = 2;
  opt.seed = 7;
  const FitResult fit = fit_hyperparameters(start, prior, NumericsOptions{}, d.X, d.y, opt);
  ASSERT_TRUE(fit.success);
  EXPECT_GT(fit.iterations, 3);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(fit.hyper.lengthscales[a], truth.lengthscales[a], 0.15 * truth.lengthscales[a]) << "axis " << a;
  EXPECT_NEAR(fit.hyper.signal_std, truth.signal_std, 0.4 * truth.signal_std);
  EXPECT_EQ(fit.hyper.noise_std, truth.noise_std);
  EXPECT_GE(fit.log_marginal_likelihood, log_marginal_likelihood(truth, prior, NumericsOptions{}, d.X, d.y) - 1e-6);

  // Noise learned too.
  opt.learn_noise = true;
  start.noise_std = 0.3;
  const FitResult fit2 = fit_hyperparameters(start, prior, NumericsOptions{}, d.X, d.y, opt);
  ASSERT_TRUE(fit2.success);
  EXPECT_NEAR(fit2.hyper.noise_std, truth.noise_std, 0.15 * truth.noise_std);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(fit2.hyper.lengthscales[a], truth.lengthscales[a], 0.15 * truth.lengthscales[a]) << "axis " << a;
}

TEST(GpFit, IsDeterministicAndRespectsBounds) {
  Hyperparameters truth;
  truth.lengthscales = {60, 90, 6};
  truth.signal_std = 1;
  truth.noise_std = 0.05;
  const Data d = draw_from_gp(truth, PriorMean{}, 120, 5);
  FitOptions opt;
  opt.starts = 3;
  opt.bounds.lengthscale = {1, 40};  // the truth is outside: the fit must stop at the bound
  const FitResult a = fit_hyperparameters(Hyperparameters{}, PriorMean{}, NumericsOptions{}, d.X, d.y, opt);
  const FitResult b = fit_hyperparameters(Hyperparameters{}, PriorMean{}, NumericsOptions{}, d.X, d.y, opt);
  EXPECT_EQ(a.hyper.lengthscales, b.hyper.lengthscales);
  EXPECT_EQ(a.log_marginal_likelihood, b.log_marginal_likelihood);
  for (int k = 0; k < 3; ++k) EXPECT_LE(a.hyper.lengthscales[k], 40.0 * (1 + 1e-12));
  EXPECT_NEAR(a.hyper.lengthscales[1], 40.0, 1e-6);
}

}  // namespace
}  // namespace floe::gp
