// load_gp_config and the grid helpers.
#include <gtest/gtest.h>

#include "floe/core/config.hpp"
#include "floe/gp/config.hpp"
#include "floe/gp/grid.hpp"
#include "gp_test_support.hpp"

namespace floe::gp {
namespace {

GpConfig load(const std::string& text) {
  const auto doc = floe::core::ConfigDocument::from_string(text, "run.yaml");
  GpConfig c;
  load_gp_config(doc.section("gp"), c);
  return c;
}

std::string error_of(const std::string& text) {
  return test::config_error([&] { load(text); });
}

TEST(GpConfig, DefaultsAreThePaperMission) {
  const GpConfig c = load("gp: {}\n");
  EXPECT_DOUBLE_EQ(c.hyper.signal_std, 0.175);
  EXPECT_EQ(c.hyper.lengthscales, Eigen::Vector3d(125, 125, 6.3));
  EXPECT_DOUBLE_EQ(c.hyper.noise_std, 0.001);
  EXPECT_EQ(c.prior.kind, PriorMean::Kind::Gaussian);
  EXPECT_EQ(c.prior.center, Eigen::Vector3d(150, 150, 10));
  EXPECT_EQ(c.prior.lengthscales, Eigen::Vector3d(125, 125, 6.3));
  EXPECT_DOUBLE_EQ(c.prior.amplitude, 1.0);
  EXPECT_EQ(c.options.budget.max_samples, 2000u);
  EXPECT_EQ(c.options.filter.box_max, Eigen::Vector3d(300, 300, 30));
  EXPECT_DOUBLE_EQ(c.options.filter.value_min, -0.1);
  EXPECT_FALSE(c.fit.enabled);
  // floe-gp's schedule.
  EXPECT_DOUBLE_EQ(c.rate, 5.0);
  EXPECT_DOUBLE_EQ(c.snapshot_period, 30.0);
  EXPECT_DOUBLE_EQ(c.map_period, 60.0);
  EXPECT_EQ(c.map_grid, (std::array<double, 3>{16, 16, 7}));
  EXPECT_DOUBLE_EQ(c.fit_apply_delay, 5.0);
  const GaussianProcess gp = make_gp(c);
  EXPECT_EQ(gp.diagonal(), 1e-6);  // no jitter needed in the mission
}

TEST(GpConfig, ReadsEveryKey) {
  const GpConfig c = load(R"(
gp:
  rate: 2
  snapshot_period: 10
  map_period: 0
  map_grid: [8, 9, 3]
  fit_apply_delay: 1.5
  hyperparameters: {signal_std: 0.3, lengthscales: [100, 110, 5], noise_std: 0.002}
  prior_mean: {type: constant, value: 0.25}
  numerics: {jitter_ratio: 1.0e-7, min_pivot_ratio: 2, duplicate_policy: refactor, jitter_growth: 4, max_jitter_ratio: 0.01}
  budget: {max_samples: 500, removal: least_informative}
  filter: {box: {x: [-10, 310], y: [0, 200], z: [1, 29]}, value_range: [-1, 50]}
  fit: {enabled: true, period_s: 30, starts: 6, seed: 9, learn_noise: true, max_evaluations: 50,
        bounds: {signal_std: [0.05, 2], lengthscale: [2, 500], noise_std: [1.0e-3, 0.1]}}
)");
  EXPECT_DOUBLE_EQ(c.rate, 2.0);
  EXPECT_DOUBLE_EQ(c.snapshot_period, 10.0);
  EXPECT_DOUBLE_EQ(c.map_period, 0.0);
  EXPECT_EQ(c.map_grid, (std::array<double, 3>{8, 9, 3}));
  EXPECT_DOUBLE_EQ(c.fit_apply_delay, 1.5);
  EXPECT_DOUBLE_EQ(c.hyper.signal_std, 0.3);
  EXPECT_EQ(c.hyper.lengthscales, Eigen::Vector3d(100, 110, 5));
  EXPECT_EQ(c.prior.kind, PriorMean::Kind::Constant);
  EXPECT_DOUBLE_EQ(c.prior.value, 0.25);
  EXPECT_DOUBLE_EQ(c.options.numerics.jitter_ratio, 1e-7);
  EXPECT_DOUBLE_EQ(c.options.numerics.min_pivot_ratio, 2);
  EXPECT_EQ(c.options.numerics.duplicate_policy, DuplicatePolicy::Refactor);
  EXPECT_DOUBLE_EQ(c.options.numerics.jitter_growth, 4);
  EXPECT_DOUBLE_EQ(c.options.numerics.max_jitter_ratio, 0.01);
  EXPECT_EQ(c.options.budget.max_samples, 500u);
  EXPECT_EQ(c.options.budget.removal, RemovalPolicy::LeastInformative);
  EXPECT_EQ(c.options.filter.box_min, Eigen::Vector3d(-10, 0, 1));
  EXPECT_EQ(c.options.filter.box_max, Eigen::Vector3d(310, 200, 29));
  EXPECT_DOUBLE_EQ(c.options.filter.value_max, 50);
  EXPECT_TRUE(c.fit.enabled);
  EXPECT_DOUBLE_EQ(c.fit.period_s, 30);
  EXPECT_EQ(c.fit.starts, 6);
  EXPECT_EQ(c.fit.seed, 9u);
  EXPECT_TRUE(c.fit.learn_noise);
  EXPECT_EQ(c.fit.max_evaluations, 50);
  EXPECT_EQ(c.fit.bounds.lengthscale, Eigen::Vector2d(2, 500));
  EXPECT_EQ(c.fit.bounds.noise_std, Eigen::Vector2d(1e-3, 0.1));
}

TEST(GpConfig, ErrorsNameTheKey) {
  EXPECT_EQ(error_of("gp: {rate: 0}"), "run.yaml: gp.rate: expected a number in [0.001, 1000], got '0'");
  EXPECT_EQ(error_of("gp: {snapshot_period: 0}"),
            "run.yaml: gp.snapshot_period: expected a number in [0.01, 1000000], got '0'");
  EXPECT_EQ(error_of("gp: {map_period: -1}"), "run.yaml: gp.map_period: expected a number in [0, 1000000], got '-1'");
  EXPECT_EQ(error_of("gp: {map_grid: [16, 16, 0.5]}").rfind(
                "run.yaml: gp.map_grid: expected three whole numbers of points in [1, 200]", 0),
            0u);
  EXPECT_EQ(error_of("gp: {fit_apply_delay: -2}"),
            "run.yaml: gp.fit_apply_delay: expected a number in [0, 1000000], got '-2'");
  EXPECT_EQ(error_of("gp: {numerics: {duplicate_policy: average}}"),
            "run.yaml: gp.numerics.duplicate_policy: expected one of merge, skip, refactor, got 'average'");
  EXPECT_EQ(error_of("gp: {budget: {max_samples: 0}}"), "run.yaml: gp.budget.max_samples: expected an integer >= 1, got '0'");
  EXPECT_EQ(error_of("gp: {filter: {box: {x: [300, 0]}}}"),
            "run.yaml: gp.filter.box.x: expected a sequence [lo, hi] of finite numbers with lo <= hi, got a sequence of 2");
  EXPECT_EQ(error_of("gp: {hyperparameters: {lengthscales: [1, 0, 1]}}"),
            "run.yaml: gp.hyperparameters.lengthscales: expected a sequence of 3 finite numbers > 0, got a sequence of 3");
  EXPECT_EQ(error_of("gp: {numerics: {jitter_ratio: 0}}"),
            "run.yaml: gp.numerics.jitter_ratio: expected a number in [1e-15, 1], got '0'");
  EXPECT_EQ(error_of("gp: {fit: {bounds: {lengthscale: [0, 10]}}}"),
            "run.yaml: gp.fit.bounds.lengthscale: expected a sequence [lo, hi] of finite numbers with 0 < lo <= hi, got a sequence of 2");
  EXPECT_EQ(error_of("gp: {prior_mean: {type: constant}}"),
            "run.yaml: gp.prior_mean.value: expected a number in [-10000, 10000], got nothing (the key is missing)");
  EXPECT_EQ(error_of("gp: {jitter: 1}"), "run.yaml: gp.jitter: expected a known key here, got an unknown key");
  EXPECT_EQ(error_of("gp: {fit: {enable: true}}"), "run.yaml: gp.fit.enable: expected a known key here, got an unknown key");
}

TEST(GpGrid, MatchesPointPredictions) {
  GaussianProcess gp(Hyperparameters{}, test::paper_prior());
  const auto xs = test::lawnmower(50);
  for (std::size_t i = 0; i < xs.size(); ++i) gp.add(i, xs[i], test::chla(xs[i]));
  const GridPrediction g = predict_grid(gp, {0, 0, 0}, {300, 300, 30}, {7, 5, 3});
  ASSERT_EQ(g.mean.size(), 105u);
  EXPECT_DOUBLE_EQ(g.x[6], 300.0);
  EXPECT_DOUBLE_EQ(g.z[1], 15.0);
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t j = 0; j < 5; ++j)
      for (std::size_t i = 0; i < 7; ++i) {
        const PointPrediction p = gp.predict(g.point(i, j, k), Derivatives::None);
        EXPECT_EQ(g.mean[g.index(i, j, k)], p.mean);
        EXPECT_EQ(g.variance[g.index(i, j, k)], p.variance);
      }
  const GridPrediction s = predict_slices(gp, {0, 0}, {300, 300}, {4, 4}, {5.0, 12.5});
  ASSERT_EQ(s.mean.size(), 32u);
  EXPECT_EQ(s.mean[s.index(3, 2, 1)], gp.predict({300, 200, 12.5}, Derivatives::None).mean);
  EXPECT_THROW(predict_grid(gp, {0, 0, 0}, {1, 1, 1}, {0, 1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace floe::gp
