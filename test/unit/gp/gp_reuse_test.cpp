// Reuse of v = L^-1 k between predictions (gaussian_process.cpp): a hit
// only for the same points (bitwise), model state and kernel set on the same
// thread, never a stale value after a mutation, and bit-identical results.
// Also: the AVX-512 prediction passes and solves equal the other sets'.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <thread>
#include <random>
#include <vector>

#include "gp_test_support.hpp"
#include "linalg.hpp"
#include "predict_kernels.hpp"

namespace floe::gp {
namespace {

using test::Rng;

GaussianProcess model(std::uint64_t seed, std::size_t n) {
  Rng rng(seed);
  GaussianProcess gp(Hyperparameters{}, test::paper_prior());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = rng.point({0, 0, 0}, {300, 300, 30});
    gp.add(i, p, test::chla(p) + 0.001 * rng.normal());
  }
  return gp;
}

Eigen::Matrix3Xd points(std::uint64_t seed, int count) {
  Rng rng(seed);
  Eigen::Matrix3Xd pts(3, count);
  for (int j = 0; j < count; ++j) pts.col(j) = rng.point({0, 0, 0}, {300, 300, 30});
  return pts;
}

void expect_bit_equal(const std::vector<PointPrediction>& a, const std::vector<PointPrediction>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].mean, b[j].mean) << j;
    EXPECT_EQ(a[j].variance, b[j].variance) << j;
    EXPECT_EQ(a[j].mean_gradient, b[j].mean_gradient) << j;
    EXPECT_EQ(a[j].variance_gradient, b[j].variance_gradient) << j;
    EXPECT_EQ(a[j].mean_hessian, b[j].mean_hessian) << j;
    EXPECT_EQ(a[j].variance_hessian, b[j].variance_hessian) << j;
  }
}

// The prediction with the reuse switched off (computed from scratch).
std::vector<PointPrediction> fresh(const GaussianProcess& gp, const Eigen::Matrix3Xd& pts, Derivatives d) {
  detail::set_prediction_reuse(false);
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, d, out);
  detail::set_prediction_reuse(true);
  return out;
}

class GpReuse : public ::testing::Test {
 protected:
  void SetUp() override { detail::set_prediction_reuse(true); }
  void TearDown() override {
    detail::set_prediction_reuse(true);
    detail::use_kernels("avx512") || detail::use_kernels("avx2-fma") || detail::use_kernels("generic");
  }
  static unsigned long long hits() { return detail::prediction_reuse_hits(); }
};

TEST_F(GpReuse, SamePointsHitAndGiveTheSameBits) {
  const GaussianProcess gp = model(1, 150);
  for (int count : {1, 3, 20, 32}) {
    const Eigen::Matrix3Xd pts = points(2 + count, count);
    for (Derivatives d : {Derivatives::Gradient, Derivatives::Hessian, Derivatives::None}) {
      std::vector<PointPrediction> none, out;
      gp.predict_batch(pts, Derivatives::None, none);
      const unsigned long long before = hits();
      gp.predict_batch(pts, d, out);
      EXPECT_EQ(hits(), before + 1) << count;
      expect_bit_equal(out, fresh(gp, pts, d));
    }
    // A Hessian leaves the stored v alone: the next call at these points hits again.
    std::vector<PointPrediction> out;
    const unsigned long long before = hits();
    gp.predict_batch(pts, Derivatives::Hessian, out);
    gp.predict_batch(pts, Derivatives::Hessian, out);
    EXPECT_EQ(hits(), before + 2);
    expect_bit_equal(out, fresh(gp, pts, Derivatives::Hessian));
  }
}

TEST_F(GpReuse, DifferentPointsDoNotHit) {
  const GaussianProcess gp = model(3, 120);
  const Eigen::Matrix3Xd pts = points(4, 20);
  std::vector<PointPrediction> out;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3Xd other = pts;
    other(k, 7) = std::nextafter(other(k, 7), 1e9);  // one ulp of one coordinate
    gp.predict_batch(pts, Derivatives::None, out);
    const unsigned long long before = hits();
    gp.predict_batch(other, Derivatives::Hessian, out);
    EXPECT_EQ(hits(), before);
    expect_bit_equal(out, fresh(gp, other, Derivatives::Hessian));
  }
  // Fewer points (a prefix of the stored ones) do not hit either.
  gp.predict_batch(pts, Derivatives::None, out);
  const unsigned long long before = hits();
  gp.predict_batch(pts.leftCols(19), Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
  expect_bit_equal(out, fresh(gp, pts.leftCols(19), Derivatives::Hessian));
  // -0.0 and +0.0 are different points for the key (bitwise).
  Eigen::Matrix3Xd zero = pts;
  zero(0, 0) = 0.0;
  gp.predict_batch(zero, Derivatives::None, out);
  zero(0, 0) = -0.0;
  const unsigned long long before_zero = hits();
  gp.predict_batch(zero, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before_zero);
}

// Every mutation between the calls: no hit, and the values of the new state.
TEST_F(GpReuse, MutationsInvalidate) {
  const Eigen::Matrix3Xd pts = points(5, 20);
  const std::vector<std::function<void(GaussianProcess&)>> mutations = {
      [](GaussianProcess& g) { g.add(100000, {150, 150, 10}, 0.4); },
      [](GaussianProcess& g) { g.add_sample({10, 20, 5}, 0.1); },
      [](GaussianProcess& g) { ASSERT_TRUE(g.remove(g.ids()[3])); },
      [](GaussianProcess& g) {
        Hyperparameters h = g.hyperparameters();
        h.signal_std *= 1.1;
        g.set_hyperparameters(h);
      },
      [](GaussianProcess& g) { g.rebuild(); },
      // A merge (the near-duplicate of a sample): the factor stays, alpha changes.
      [](GaussianProcess& g) { g.add(100001, g.positions().col(5), 0.9); },
  };
  for (std::size_t k = 0; k < mutations.size(); ++k) {
    GaussianProcess gp = model(6, 100);
    std::vector<PointPrediction> out;
    gp.predict_batch(pts, Derivatives::None, out);
    mutations[k](gp);
    for (Derivatives d : {Derivatives::None, Derivatives::Gradient, Derivatives::Hessian}) {
      const unsigned long long before = hits();
      gp.predict_batch(pts, d, out);
      if (d == Derivatives::None) {
        EXPECT_EQ(hits(), before) << k;
      }
      expect_bit_equal(out, fresh(gp, pts, d));
    }
  }
}

// A rebuild of an unchanged model gives the same bits but a new state: no hit
// (the key is the state's identity, not its contents). Copies share a state
// until one of them is mutated.
TEST_F(GpReuse, CopiesShareTheirStateUntilAMutation) {
  const Eigen::Matrix3Xd pts = points(7, 20);
  GaussianProcess a = model(8, 90);
  GaussianProcess b = a;
  std::vector<PointPrediction> out, out_a;
  // Grow this thread's workspace first (a larger model), so that b's growth
  // by one sample below does not reallocate, and discard, the stored v.
  model(30, 200).predict_batch(pts, Derivatives::Hessian, out);
  a.predict_batch(pts, Derivatives::None, out);
  unsigned long long before = hits();
  b.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before + 1);
  expect_bit_equal(out, fresh(a, pts, Derivatives::Hessian));

  b.predict_batch(pts, Derivatives::None, out);
  b.add(5000, {100, 100, 12}, 0.7);  // b gets its own state
  before = hits();
  b.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
  expect_bit_equal(out, fresh(b, pts, Derivatives::Hessian));
  // a kept the old state, whose v is still the stored one (b's Hessian does
  // not store): a hits, with its own values.
  before = hits();
  a.predict_batch(pts, Derivatives::Hessian, out_a);
  EXPECT_EQ(hits(), before + 1);
  expect_bit_equal(out_a, fresh(a, pts, Derivatives::Hessian));
}

// Growing the workspace discards the stored v: a larger model's prediction
// between a None call and the Hessian call must not leave a stale hit.
TEST_F(GpReuse, WorkspaceGrowthInvalidates) {
  const Eigen::Matrix3Xd pts = points(31, 20);
  std::thread([&] {  // a fresh thread: a fresh, small workspace
    const GaussianProcess small = model(32, 40), large = model(33, 400);
    std::vector<PointPrediction> out, big;
    small.predict_batch(pts, Derivatives::None, out);
    large.predict_batch(pts, Derivatives::Gradient, big);  // grows every buffer
    const unsigned long long before = hits();
    small.predict_batch(pts, Derivatives::Hessian, out);
    EXPECT_EQ(hits(), before);
    expect_bit_equal(out, fresh(small, pts, Derivatives::Hessian));
  }).join();
}

TEST_F(GpReuse, OtherModelsDoNotHit) {
  const Eigen::Matrix3Xd pts = points(9, 20);
  std::vector<PointPrediction> out;
  {
    const GaussianProcess g1 = model(10, 80);
    g1.predict_batch(pts, Derivatives::None, out);
  }
  // Same samples, a separate construction (and maybe g1's address).
  const GaussianProcess g2 = model(10, 80);
  unsigned long long before = hits();
  g2.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
  expect_bit_equal(out, fresh(g2, pts, Derivatives::Hessian));
  // A different model of the same size.
  const GaussianProcess g3 = model(11, 80);
  g2.predict_batch(pts, Derivatives::None, out);
  before = hits();
  g3.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
  expect_bit_equal(out, fresh(g3, pts, Derivatives::Hessian));
  // Switched off: no hit.
  g3.predict_batch(pts, Derivatives::None, out);
  detail::set_prediction_reuse(false);
  before = hits();
  g3.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
}

TEST_F(GpReuse, ThreadsKeepTheirOwn) {
  const GaussianProcess gp = model(12, 100);
  const Eigen::Matrix3Xd pts = points(13, 20);
  std::vector<PointPrediction> here;
  gp.predict_batch(pts, Derivatives::None, here);
  unsigned long long other_hits = 99;
  std::vector<PointPrediction> there;
  std::thread t([&] {
    const unsigned long long before = detail::prediction_reuse_hits();
    gp.predict_batch(pts, Derivatives::Hessian, there);
    other_hits = detail::prediction_reuse_hits() - before;
  });
  t.join();
  EXPECT_EQ(other_hits, 0u);
  std::vector<PointPrediction> mine;
  const unsigned long long before = hits();
  gp.predict_batch(pts, Derivatives::Hessian, mine);
  EXPECT_EQ(hits(), before + 1);
  expect_bit_equal(mine, there);
}

TEST_F(GpReuse, KernelSetIsPartOfTheKey) {
  const GaussianProcess gp = model(14, 100);
  const Eigen::Matrix3Xd pts = points(15, 20);
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, Derivatives::None, out);
  ASSERT_TRUE(detail::use_kernels("generic"));
  const unsigned long long before = hits();
  gp.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before);
  expect_bit_equal(out, fresh(gp, pts, Derivatives::Hessian));
}

// More than one block of 32 points: only the last block's v is kept.
TEST_F(GpReuse, ManyPointsStayCorrect) {
  const GaussianProcess gp = model(16, 100);
  const Eigen::Matrix3Xd pts = points(17, 45);
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, Derivatives::None, out);
  const unsigned long long before = hits();
  gp.predict_batch(pts, Derivatives::Hessian, out);
  EXPECT_EQ(hits(), before + 1);
  expect_bit_equal(out, fresh(gp, pts, Derivatives::Hessian));
  gp.predict_batch(pts, Derivatives::None, out);
  expect_bit_equal(out, fresh(gp, pts, Derivatives::None));
}

// The kernel sets agree bit for bit on whole predictions (the AVX-512
// passes of predict_kernels.cpp against the generic ones, the blocked
// solves against the AVX2 ones), for all derivative levels and batch sizes.
TEST(GpKernelSets, PredictionsAvx512EqualAvx2BitForBit) {
  if (!detail::use_kernels("avx512")) GTEST_SKIP() << "no AVX-512 on this CPU";
  detail::set_prediction_reuse(false);
  for (std::size_t n : {7, 130, 333}) {
    const GaussianProcess gp = model(20 + n, n);
    for (int count : {1, 2, 5, 8, 13, 20, 32, 45}) {
      const Eigen::Matrix3Xd pts = points(30 + count, count);
      for (Derivatives d : {Derivatives::None, Derivatives::Gradient, Derivatives::Hessian}) {
        std::vector<PointPrediction> a, b;
        ASSERT_TRUE(detail::use_kernels("avx512"));
        gp.predict_batch(pts, d, a);
        ASSERT_TRUE(detail::use_kernels("avx2-fma"));
        gp.predict_batch(pts, d, b);
        expect_bit_equal(a, b);
      }
    }
  }
  detail::use_kernels("avx512");
  detail::set_prediction_reuse(true);
}

// The AVX2 passes of predict_kernels.cpp against the generic loops, bit for
// bit: kernel exponents (padding columns -inf), point sums at every level and
// both weight forms, the Hessian's right-hand sides and the sums of squares,
// for widths that leave partial vectors and partial passes of groups.
TEST(GpKernelSets, Avx2PassesEqualGenericBitForBit) {
  if (!detail::use_kernels("avx2-fma")) GTEST_SKIP() << "no AVX2 + FMA on this CPU";
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  const auto both = [](const std::function<void()>& run) {
    EXPECT_TRUE(detail::use_kernels("avx2-fma"));
    run();
    EXPECT_TRUE(detail::use_kernels("generic"));
  };
  for (std::size_t count : {1u, 3u, 4u, 7u, 12u, 20u, 31u, 32u}) {
    detail::PointBlock p;
    p.count = count;
    p.ldk = (count + 3) / 4 * 4;
    for (std::size_t j = 0; j < p.ldk; ++j) {
      p.x[j] = j < count ? u(rng) : 0.0;
      p.y[j] = j < count ? u(rng) : 0.0;
      p.z[j] = j < count ? u(rng) : 0.0;
    }
    const std::size_t m = 97, ldw = p.ldk + 4;
    std::vector<double> xs(3 * m), k(m * p.ldk), rw(m), w(m * ldw);
    for (auto& v : xs) v = u(rng);
    for (auto& v : k) v = std::exp(u(rng) / 10.0);
    for (auto& v : rw) v = u(rng);
    for (auto& v : w) v = u(rng);
    const double inv_l2[3] = {1.0 / 900.0, 1.0 / 1600.0, 1.0 / 25.0};

    std::vector<double> ea(m * p.ldk), eb(m * p.ldk);
    both([&] { detail::kernel_exponents(p, xs.data(), m, inv_l2, ea.data()); });
    detail::kernel_exponents(p, xs.data(), m, inv_l2, eb.data());
    for (std::size_t e = 0; e < ea.size(); ++e) ASSERT_EQ(ea[e], eb[e]) << "exponent " << e << " count " << count;

    for (int level : {0, 1, 2}) {
      for (bool by_row : {true, false}) {
        detail::PointSums a, b;
        both([&] { detail::point_sums(level, p, xs.data(), m, k.data(), by_row ? rw.data() : nullptr, w.data(), ldw, a); });
        detail::point_sums(level, p, xs.data(), m, k.data(), by_row ? rw.data() : nullptr, w.data(), ldw, b);
        const int rows = level == 0 ? 1 : (level == 1 ? 4 : 10);
        for (int c = 0; c < rows; ++c)
          for (std::size_t j = 0; j < p.ldk; ++j)
            ASSERT_EQ(a.s[c][j], b.s[c][j]) << "count " << count << " level " << level << " row " << c << " col " << j;
      }
    }

    for (bool with_k : {false, true}) {
      const std::size_t width = 4 * count + 4, ldr = width + 2;
      std::vector<double> ra(m * ldr, 7.0), rb(m * ldr, 7.0);
      both([&] { detail::hessian_rhs(p, xs.data(), m, k.data(), inv_l2, ra.data(), ldr, width, with_k); });
      detail::hessian_rhs(p, xs.data(), m, k.data(), inv_l2, rb.data(), ldr, width, with_k);
      for (std::size_t e = 0; e < ra.size(); ++e) ASSERT_EQ(ra[e], rb[e]) << "rhs " << e << " count " << count;

      double qa[detail::kMaxPoints] = {}, qb[detail::kMaxPoints] = {};
      double uua[6][detail::kMaxPoints] = {}, uub[6][detail::kMaxPoints] = {};
      const double* uptr = with_k ? ra.data() : nullptr;
      both([&] { detail::square_sums(p, m, k.data(), p.ldk, uptr, ldr, qa, uptr ? uua : nullptr); });
      detail::square_sums(p, m, k.data(), p.ldk, uptr, ldr, qb, uptr ? uub : nullptr);
      for (std::size_t j = 0; j < detail::kMaxPoints; ++j) {
        ASSERT_EQ(qa[j], qb[j]) << "q " << j << " count " << count;
        for (int c = 0; c < 6; ++c) ASSERT_EQ(uua[c][j], uub[c][j]) << "uu " << c << " " << j << " count " << count;
      }
    }
  }
  detail::use_kernels("avx512") || detail::use_kernels("avx2-fma");
}

}  // namespace
}  // namespace floe::gp
