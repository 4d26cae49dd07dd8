// Incremental factor: adds, removals, budget, duplicates, filter, replica determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gp_test_support.hpp"

namespace floe::gp {
namespace {

using test::DenseGp;
using test::Rng;

Hyperparameters well_conditioned() { return test::hyperparameters(0.5, {40.0, 40.0, 4.0}, 0.05); }

Hyperparameters paper_hyper() { return Hyperparameters{}; }

DenseGp dense_of(const GaussianProcess& gp) {
  return DenseGp(gp.hyperparameters(), gp.prior_mean(), gp.positions(), gp.values(), gp.diagonal());
}

// max |mean - dense| / max |dense mean| and max |var - dense| / sigma^2 over random points.
std::pair<double, double> relative_error(const GaussianProcess& gp, std::uint64_t seed, int points = 60) {
  const DenseGp dense = dense_of(gp);
  Rng rng(seed);
  double em = 0, ev = 0, mmax = 0;
  const double s2 = gp.hyperparameters().signal_std * gp.hyperparameters().signal_std;
  for (int t = 0; t < points; ++t) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {300, 300, 30});
    const PointPrediction a = gp.predict(p, Derivatives::None);
    const double m = dense.mean(p), v = std::max(0.0, dense.variance(p));
    em = std::max(em, std::abs(a.mean - m));
    ev = std::max(ev, std::abs(a.variance - v) / s2);
    mmax = std::max(mmax, std::abs(m));
  }
  return {em / mmax, ev};
}

TEST(GpIncremental, ThousandAddsAndHundredRemovalsMatchDense) {
  for (PriorMean prior : {PriorMean{}, test::paper_prior()}) {
    GaussianProcess gp(well_conditioned(), prior);
    Rng rng(17);
    for (std::uint64_t i = 0; i < 1000; ++i) {
      const Eigen::Vector3d p = rng.point({0, 0, 0}, {300, 300, 30});
      ASSERT_EQ(gp.add(i, p, test::chla(p) + 0.05 * rng.normal()), AddResult::Added);
    }
    std::vector<std::uint64_t> ids = gp.ids();
    for (int r = 0; r < 100; ++r) {
      const auto k = static_cast<std::size_t>(rng.uniform() * static_cast<double>(ids.size()));
      ASSERT_TRUE(gp.remove(ids[k]));
      ids.erase(ids.begin() + static_cast<std::ptrdiff_t>(k));
    }
    EXPECT_FALSE(gp.remove(123456));
    EXPECT_EQ(gp.size(), 900u);
    EXPECT_EQ(gp.ids(), ids);
    EXPECT_EQ(gp.statistics().added, 1000u);
    EXPECT_EQ(gp.statistics().removed, 100u);
    EXPECT_EQ(gp.statistics().refactorizations, 0u);
    const auto [em, ev] = relative_error(gp, 5);
    EXPECT_LE(em, 1e-9);
    EXPECT_LE(ev, 1e-9);
    // The factor itself.
    const DenseGp dense = dense_of(gp);
    const Eigen::MatrixXd Ld = dense.llt.matrixL();
    EXPECT_LE((gp.cholesky_factor() - Ld).norm(), 1e-9 * Ld.norm());
    EXPECT_LE((gp.alpha() - dense.alpha).norm(), 1e-9 * dense.alpha.norm());
  }
}

TEST(GpIncremental, BudgetOldestKeepsTheNewest) {
  GpOptions opt;
  opt.budget.max_samples = 300;
  opt.budget.removal = RemovalPolicy::Oldest;
  GaussianProcess gp(well_conditioned(), test::paper_prior(), opt);
  Rng rng(2);
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {300, 300, 30});
    gp.add(i, p, test::chla(p));
  }
  EXPECT_EQ(gp.size(), 300u);
  EXPECT_EQ(gp.ids().front(), 700u);
  EXPECT_EQ(gp.ids().back(), 999u);
  EXPECT_EQ(gp.statistics().removed_by_budget, 700u);
  const auto [em, ev] = relative_error(gp, 6);
  EXPECT_LE(em, 1e-9);
  EXPECT_LE(ev, 1e-9);
}

TEST(GpIncremental, BudgetLeastInformativeDropsTheBestPredictedSample) {
  GpOptions opt;
  opt.budget.max_samples = 40;
  opt.budget.removal = RemovalPolicy::LeastInformative;
  GaussianProcess gp(well_conditioned(), PriorMean{}, opt);
  Rng rng(8);
  for (std::uint64_t i = 0; i < 120; ++i) {
    // Clustered samples so that some are clearly redundant.
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {120, 120, 12});
    if (gp.size() == 40) {
      // Expected victim: the largest [K^-1]_ii of the 41 samples, from a dense inverse.
      Eigen::Matrix3Xd X(3, 41);
      X.leftCols(40) = gp.positions();
      X.col(40) = p;
      Eigen::MatrixXd K(41, 41);
      for (int a = 0; a < 41; ++a)
        for (int b = 0; b < 41; ++b) K(a, b) = se_ard_kernel(gp.hyperparameters(), X.col(a), X.col(b));
      K.diagonal().array() += gp.diagonal();
      const Eigen::VectorXd d = K.inverse().diagonal();
      Eigen::Index victim = 0;
      d.maxCoeff(&victim);
      std::vector<std::uint64_t> before = gp.ids();
      before.push_back(i);
      gp.add(i, p, 0.1 * rng.normal());
      ASSERT_EQ(gp.size(), 40u);
      const auto after = gp.ids();
      EXPECT_EQ(std::find(after.begin(), after.end(), before[static_cast<std::size_t>(victim)]), after.end());
    } else {
      gp.add(i, p, 0.1 * rng.normal());
    }
  }
  EXPECT_EQ(gp.statistics().removed_by_budget, 80u);
  const auto [em, ev] = relative_error(gp, 7);
  EXPECT_LE(em, 1e-9);
  EXPECT_LE(ev, 1e-9);
}

// The paper's near-singular setting: l = [125, 125, 6.3], sigma_n = 0.001,
// samples 10 m apart. Documented tolerance against the dense double solve of
// the same system: |dm| <= 1e-8 mg/m^3 and |dV| <= 1e-10 sigma^2 (against
// a long-double solve the model is within ~2e-11 and ~7e-13, gp_numerics_study,
// so this bounds both doubles' rounding with margin); every output finite.
TEST(GpIncremental, PaperNearSingularSettingStaysAccurate) {
  GaussianProcess gp(paper_hyper(), test::paper_prior());
  const auto xs = test::lawnmower(1000);
  Rng rng(3);
  for (std::size_t i = 0; i < xs.size(); ++i) gp.add(i, xs[i], test::chla(xs[i]) + 0.001 * rng.normal());
  for (std::uint64_t id = 0; id < 100; ++id) ASSERT_TRUE(gp.remove(id));
  EXPECT_EQ(gp.size(), 900u);
  EXPECT_EQ(gp.diagonal(), 1e-6);  // no jitter needed
  EXPECT_EQ(gp.statistics().merged + gp.statistics().skipped + gp.statistics().jitter_escalations, 0u);
  const DenseGp dense = dense_of(gp);
  std::vector<Eigen::Vector3d> q;
  for (int t = 0; t < 100; ++t) q.push_back(rng.point({0, 0, 0}, {300, 300, 30}));
  for (std::size_t i = 100; i + 1 < xs.size(); i += 37) q.push_back(0.5 * (xs[i] + xs[i + 1]));
  const double s2 = 0.175 * 0.175;
  for (const auto& p : q) {
    const PointPrediction a = gp.predict(p, Derivatives::Hessian);
    ASSERT_TRUE(std::isfinite(a.mean) && std::isfinite(a.variance) && a.mean_gradient.allFinite() &&
                a.variance_gradient.allFinite() && a.mean_hessian.allFinite() && a.variance_hessian.allFinite());
    EXPECT_GE(a.variance, 0.0);
    EXPECT_NEAR(a.mean, dense.mean(p), 1e-8);
    EXPECT_NEAR(a.variance, std::max(0.0, dense.variance(p)), 1e-10 * s2);
  }
}

TEST(GpIncremental, LogMarginalLikelihoodMatchesDense) {
  GaussianProcess gp(well_conditioned(), test::paper_prior());
  Rng rng(12);
  for (std::uint64_t i = 0; i < 200; ++i) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {300, 300, 30});
    gp.add(i, p, test::chla(p) + 0.05 * rng.normal());
  }
  for (std::uint64_t id = 0; id < 200; id += 7) gp.remove(id);
  const DenseGp dense = dense_of(gp);
  Eigen::VectorXd r(gp.size());
  const Eigen::Matrix3Xd X = gp.positions();
  for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = gp.values()[i] - gp.prior_mean().value_at(X.col(i));
  const Eigen::MatrixXd L = dense.llt.matrixL();
  const double expected = -0.5 * r.dot(dense.alpha) - L.diagonal().array().log().sum() -
                          0.5 * static_cast<double>(r.size()) * std::log(2 * M_PI);
  EXPECT_NEAR(gp.log_marginal_likelihood(), expected, 1e-9 * std::abs(expected));
}

TEST(GpIncremental, FilterRejectsAndCountsByReason) {
  GpOptions opt;
  opt.filter.box_min = {0, 0, 0};
  opt.filter.box_max = {300, 300, 30};
  opt.filter.value_min = -0.1;
  opt.filter.value_max = 100;
  GaussianProcess gp(paper_hyper(), test::paper_prior(), opt);
  const double nan = std::nan(""), inf = INFINITY;
  EXPECT_EQ(gp.add(1, {10, 10, 10}, 0.5), AddResult::Added);
  EXPECT_EQ(gp.add(2, {nan, 10, 10}, 0.5), AddResult::RejectedNonFinite);
  EXPECT_EQ(gp.add(3, {10, 10, 10}, inf), AddResult::RejectedNonFinite);
  EXPECT_EQ(gp.add(4, {10, 10, 10}, nan), AddResult::RejectedNonFinite);
  EXPECT_EQ(gp.add(5, {-1, 10, 10}, 0.5), AddResult::RejectedOutsideBox);
  EXPECT_EQ(gp.add(6, {10, 10, 30.5}, 0.5), AddResult::RejectedOutsideBox);
  EXPECT_EQ(gp.add(7, {10, 10, 10}, -0.2), AddResult::RejectedOutOfRange);
  EXPECT_EQ(gp.add(8, {10, 10, 10}, 100.5), AddResult::RejectedOutOfRange);
  EXPECT_EQ(gp.add(1, {20, 10, 10}, 0.5), AddResult::RejectedDuplicateId);
  EXPECT_EQ(gp.add(9, {300, 300, 30}, 100), AddResult::Added);
  const GpStatistics& s = gp.statistics();
  EXPECT_EQ(s.added, 2u);
  EXPECT_EQ(s.rejected_nonfinite, 3u);
  EXPECT_EQ(s.rejected_outside_box, 2u);
  EXPECT_EQ(s.rejected_out_of_range, 2u);
  EXPECT_EQ(s.rejected_duplicate_id, 1u);
  EXPECT_EQ(gp.size(), 2u);
  EXPECT_EQ(gp.ids(), (std::vector<std::uint64_t>{1, 9}));
  EXPECT_TRUE(std::isfinite(gp.predict({5, 5, 5}, Derivatives::Hessian).mean));
}

// Repeated samples at (almost) the same place. With min_pivot_ratio 1.9 a
// repeat whose latent conditional variance is below 0.9 (sigma_n^2 + jitter)
// is a near-duplicate: each policy must keep the model valid and say so.
TEST(GpIncremental, NearDuplicatesFollowThePolicy) {
  for (DuplicatePolicy policy : {DuplicatePolicy::Merge, DuplicatePolicy::Skip, DuplicatePolicy::Refactor}) {
    GpOptions opt;
    opt.numerics.min_pivot_ratio = 1.9;
    opt.numerics.duplicate_policy = policy;
    GaussianProcess gp(paper_hyper(), test::paper_prior(), opt);
    const auto xs = test::lawnmower(100);
    std::uint64_t id = 0;
    std::size_t fallbacks = 0;
    for (const auto& p : xs) {
      gp.add(id++, p, test::chla(p));
      for (int rep = 0; rep < 3; ++rep) {
        const AddResult r = gp.add(id++, p + Eigen::Vector3d(1e-9, 0, 0), test::chla(p) + 1e-4 * rep);
        if (r != AddResult::Added) ++fallbacks;
      }
    }
    const GpStatistics& s = gp.statistics();
    EXPECT_GT(fallbacks, 0u) << "the setting must trigger the fallback";
    if (policy == DuplicatePolicy::Merge) {
      EXPECT_EQ(s.merged, fallbacks);
      std::uint64_t total = 0;
      for (const auto& sample : gp.samples()) total += sample.count;
      EXPECT_EQ(total, id);  // every measurement is in some sample
    } else if (policy == DuplicatePolicy::Skip) {
      EXPECT_EQ(s.skipped, fallbacks);
      EXPECT_EQ(s.merged, 0u);
    } else {
      EXPECT_GT(s.jitter_escalations, 0u);
      EXPECT_GT(s.jitter, 0.0);
      EXPECT_GT(s.refactorizations, 0u);
      EXPECT_LE(gp.diagonal(), opt.numerics.max_jitter_ratio * 0.175 * 0.175 * (1 + 1e-12));
    }
    EXPECT_EQ(s.added + s.merged + s.skipped, id);
    EXPECT_EQ(gp.size(), s.added);
    EXPECT_GE(s.min_pivot, 1.9 * 1e-6);
    // Still the exact posterior of what it holds.
    const auto [em, ev] = relative_error(gp, 3);
    EXPECT_LE(em, 1e-7);
    EXPECT_LE(ev, 1e-7);
    Rng rng(1);
    for (int t = 0; t < 50; ++t) {
      const PointPrediction a = gp.predict(rng.point({0, 0, 0}, {300, 300, 30}), Derivatives::Hessian);
      ASSERT_TRUE(std::isfinite(a.mean) && std::isfinite(a.variance) && a.mean_gradient.allFinite() &&
                  a.variance_gradient.allFinite() && a.mean_hessian.allFinite() && a.variance_hessian.allFinite());
    }
  }
}

// No noise, the smallest jitter, exact repeats: rounding must not break the model.
TEST(GpIncremental, ExactRepeatsWithoutNoiseStayFinite) {
  Hyperparameters h = paper_hyper();
  h.noise_std = 0.0;
  GpOptions opt;
  opt.numerics.jitter_ratio = 1e-15;
  GaussianProcess gp(h, test::paper_prior(), opt);
  const auto xs = test::lawnmower(150);
  std::uint64_t id = 0;
  for (const auto& p : xs)
    for (int rep = 0; rep < 3; ++rep) gp.add(id++, p, test::chla(p));
  EXPECT_EQ(gp.statistics().added + gp.statistics().merged + gp.statistics().skipped, id);
  EXPECT_GE(gp.statistics().min_pivot, 0.5 * gp.diagonal());
  Rng rng(4);
  for (int t = 0; t < 50; ++t) {
    const PointPrediction a = gp.predict(rng.point({0, 0, 0}, {300, 300, 30}), Derivatives::Hessian);
    ASSERT_TRUE(std::isfinite(a.mean) && std::isfinite(a.variance) && a.mean_gradient.allFinite() &&
                a.variance_gradient.allFinite() && a.mean_hessian.allFinite() && a.variance_hessian.allFinite());
    EXPECT_GE(a.variance, 0.0);
  }
}

TEST(GpIncremental, CopiesAreIndependent) {
  GaussianProcess a(well_conditioned(), PriorMean{});
  a.add(0, {10, 10, 10}, 1.0);
  GaussianProcess b = a;
  b.add(1, {20, 10, 10}, 2.0);
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(b.size(), 2u);
  EXPECT_NE(a.predict({20, 10, 10}, Derivatives::None).mean, b.predict({20, 10, 10}, Derivatives::None).mean);
}

// ---- replica determinism ----

void expect_bit_identical(const GaussianProcess& a, const GaussianProcess& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.version(), b.version());
  EXPECT_EQ(a.ids(), b.ids());
  EXPECT_EQ(a.diagonal(), b.diagonal());
  const Eigen::MatrixXd La = a.cholesky_factor(), Lb = b.cholesky_factor();
  EXPECT_EQ(std::memcmp(La.data(), Lb.data(), sizeof(double) * static_cast<std::size_t>(La.size())), 0);
  const Eigen::VectorXd aa = a.alpha(), ab = b.alpha();
  EXPECT_EQ(std::memcmp(aa.data(), ab.data(), sizeof(double) * static_cast<std::size_t>(aa.size())), 0);
  Rng rng(77);
  Eigen::Matrix3Xd pts(3, 20);
  for (int j = 0; j < 20; ++j) pts.col(j) = rng.point({0, 0, 0}, {300, 300, 30});
  std::vector<PointPrediction> pa, pb;
  a.predict_batch(pts, Derivatives::Hessian, pa);
  b.predict_batch(pts, Derivatives::Hessian, pb);
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), sizeof(PointPrediction) * pa.size()), 0);
  EXPECT_EQ(a.log_marginal_likelihood(), b.log_marginal_likelihood());
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(GpReplica, SnapshotPlusOperationsIsBitIdentical) {
  for (RemovalPolicy removal : {RemovalPolicy::Oldest, RemovalPolicy::LeastInformative}) {
    GpOptions opt;
    opt.budget.max_samples = 250;
    opt.budget.removal = removal;
    opt.filter.box_min = {0, 0, 0};
    opt.filter.box_max = {300, 300, 30};
    GaussianProcess master(paper_hyper(), test::paper_prior(), opt);
    const auto xs = test::lawnmower(400);
    Rng rng(9);
    // History before the snapshot: adds (the budget removes some), explicit removals.
    for (std::uint64_t i = 0; i < 280; ++i) master.add(i, xs[i], test::chla(xs[i]) + 0.001 * rng.normal());
    for (std::uint64_t id = 100; id < 110; ++id) master.remove(id);
    master.rebuild();
    GaussianProcess replica = GaussianProcess::from_snapshot(master.hyperparameters(), master.prior_mean(),
                                                             master.options(), master.samples(), master.version());
    expect_bit_identical(master, replica);
    // The same operations on both.
    auto apply = [&](GaussianProcess& gp, std::uint64_t step) {
      const std::uint64_t i = 280 + step;
      gp.add(i, xs[i], test::chla(xs[i]));
      if (step % 9 == 3) gp.remove(i - 5);
      if (step % 13 == 5) gp.add(1000 + i, xs[i], 0.5);  // a second sample at the same place
      if (step % 17 == 0) gp.add(2000 + i, {-5, 0, 0}, 0.5);  // rejected by the filter
      if (step == 60) {
        Hyperparameters h = paper_hyper();
        h.lengthscales = {100, 110, 5.0};
        gp.set_hyperparameters(h);
      }
    };
    for (std::uint64_t step = 0; step < 120; ++step) {
      apply(master, step);
      apply(replica, step);
    }
    expect_bit_identical(master, replica);
    EXPECT_EQ(master.size(), 250u);
    // The hash sees any change of the state.
    GaussianProcess other = replica;
    ASSERT_TRUE(other.remove(other.ids()[7]));
    EXPECT_NE(other.state_hash(), master.state_hash());
    EXPECT_EQ(replica.state_hash(), master.state_hash());
  }
}

}  // namespace
}  // namespace floe::gp
