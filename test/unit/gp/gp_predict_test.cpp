// Prediction: derivatives vs central finite differences, batch vs single,
// incremental factor vs a dense solve from scratch.
#include <gtest/gtest.h>

#include <cmath>

#include "gp_test_support.hpp"

namespace floe::gp {
namespace {

using test::DenseGp;
using test::Rng;

Hyperparameters smooth_hyper() { return test::hyperparameters(0.8, {40.0, 60.0, 5.0}, 0.05); }

GaussianProcess random_model(std::uint64_t seed, std::size_t n, const PriorMean& prior) {
  Rng rng(seed);
  GaussianProcess gp(smooth_hyper(), prior);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {150, 150, 30});
    gp.add_sample(p, test::chla(p * 2.0) + 0.1 * rng.normal());
  }
  return gp;
}

std::vector<PriorMean> both_priors() {
  PriorMean constant;
  constant.kind = PriorMean::Kind::Constant;
  constant.value = 0.3;
  PriorMean gaussian = test::paper_prior();
  gaussian.center = {70, 80, 12};
  gaussian.lengthscales = {50, 70, 6};
  return {constant, gaussian};
}

TEST(GpPredict, GradientsAndHessiansMatchCentralDifferences) {
  for (const PriorMean& prior : both_priors()) {
    const GaussianProcess gp = random_model(7, 40, prior);
    Rng rng(99);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d p = rng.point({-10, -10, 0}, {160, 160, 30});
      const PointPrediction a = gp.predict(p, Derivatives::Hessian);
      const Eigen::Vector3d h = 1e-4 * smooth_hyper().lengthscales;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[k] = h[k];
        const PointPrediction fp = gp.predict(p + e, Derivatives::Gradient);
        const PointPrediction fm = gp.predict(p - e, Derivatives::Gradient);
        const double dm = (fp.mean - fm.mean) / (2 * h[k]);
        const double dv = (fp.variance - fm.variance) / (2 * h[k]);
        const double scale_m = 1.0 / h[k] * 1e-4, scale_v = 0.64 / h[k] * 1e-4;  // |f| / l
        EXPECT_NEAR(a.mean_gradient[k], dm, 1e-6 * (std::abs(dm) + scale_m)) << "trial " << trial << " k " << k;
        EXPECT_NEAR(a.variance_gradient[k], dv, 1e-6 * (std::abs(dv) + scale_v)) << "trial " << trial << " k " << k;
        for (int l = 0; l < 3; ++l) {
          const double hm = (fp.mean_gradient[l] - fm.mean_gradient[l]) / (2 * h[k]);
          const double hv = (fp.variance_gradient[l] - fm.variance_gradient[l]) / (2 * h[k]);
          const double sm = scale_m / (h[l] * 1e4), sv = scale_v / (h[l] * 1e4);
          EXPECT_NEAR(a.mean_hessian(l, k), hm, 1e-6 * (std::abs(hm) + sm)) << "trial " << trial;
          EXPECT_NEAR(a.variance_hessian(l, k), hv, 1e-6 * (std::abs(hv) + sv)) << "trial " << trial;
        }
      }
      EXPECT_LE((a.mean_hessian - a.mean_hessian.transpose()).norm(), 1e-12 * (1 + a.mean_hessian.norm()));
      EXPECT_LE((a.variance_hessian - a.variance_hessian.transpose()).norm(),
                1e-12 * (1 + a.variance_hessian.norm()));
    }
  }
}

TEST(GpPredict, PriorMeanDerivativesMatchCentralDifferences) {
  const PriorMean prior = both_priors()[1];
  Rng rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {150, 150, 30});
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = 1e-4 * prior.lengthscales[k];
      const double fd = (prior.value_at(p + e) - prior.value_at(p - e)) / (2 * e[k]);
      EXPECT_NEAR(prior.gradient(p)[k], fd, 1e-7 * (std::abs(fd) + 1.0 / prior.lengthscales[k]));
      const Eigen::Vector3d hd = (prior.gradient(p + e) - prior.gradient(p - e)) / (2 * e[k]);
      for (int l = 0; l < 3; ++l)
        EXPECT_NEAR(prior.hessian(p)(l, k), hd[l], 1e-7 * (std::abs(hd[l]) + 1.0 / (prior.lengthscales[k] * prior.lengthscales[l])));
    }
  }
}

TEST(GpPredict, NoDataGivesThePrior) {
  const PriorMean prior = both_priors()[1];
  const GaussianProcess gp(smooth_hyper(), prior);
  const Eigen::Vector3d p(60, 90, 11);
  const PointPrediction a = gp.predict(p, Derivatives::Hessian);
  EXPECT_DOUBLE_EQ(a.mean, prior.value_at(p));
  EXPECT_DOUBLE_EQ(a.variance, 0.64);
  EXPECT_EQ(a.mean_gradient, prior.gradient(p));
  EXPECT_EQ(a.mean_hessian, prior.hessian(p));
  EXPECT_EQ(a.variance_gradient, Eigen::Vector3d::Zero());
}

TEST(GpPredict, BatchEqualsSingleBitForBit) {
  for (const PriorMean& prior : both_priors()) {
    const GaussianProcess gp = random_model(11, 75, prior);
    Rng rng(3);
    for (Derivatives d : {Derivatives::None, Derivatives::Gradient, Derivatives::Hessian}) {
      Eigen::Matrix3Xd pts(3, 45);  // more than one block of right-hand sides
      for (int j = 0; j < pts.cols(); ++j) pts.col(j) = rng.point({0, 0, 0}, {150, 150, 30});
      std::vector<PointPrediction> batch;
      gp.predict_batch(pts, d, batch);
      ASSERT_EQ(batch.size(), 45u);
      for (int j = 0; j < pts.cols(); ++j) {
        const PointPrediction s = gp.predict(pts.col(j), d);
        EXPECT_EQ(batch[j].mean, s.mean);
        EXPECT_EQ(batch[j].variance, s.variance);
        EXPECT_EQ(batch[j].mean_gradient, s.mean_gradient);
        EXPECT_EQ(batch[j].variance_gradient, s.variance_gradient);
        EXPECT_EQ(batch[j].mean_hessian, s.mean_hessian);
        EXPECT_EQ(batch[j].variance_hessian, s.variance_hessian);
      }
    }
  }
}

TEST(GpPredict, MatchesDenseSolve) {
  for (const PriorMean& prior : both_priors()) {
    const GaussianProcess gp = random_model(21, 150, prior);
    const DenseGp dense(gp.hyperparameters(), prior, gp.positions(), gp.values(), gp.diagonal());
    Rng rng(4);
    for (int t = 0; t < 30; ++t) {
      const Eigen::Vector3d p = rng.point({0, 0, 0}, {150, 150, 30});
      const PointPrediction a = gp.predict(p, Derivatives::None);
      EXPECT_NEAR(a.mean, dense.mean(p), 1e-10 * (1 + std::abs(dense.mean(p))));
      EXPECT_NEAR(a.variance, dense.variance(p), 1e-10 * 0.64);
    }
  }
}

}  // namespace
}  // namespace floe::gp
