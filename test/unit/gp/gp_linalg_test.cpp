// Triangular kernels (src/gp/linalg.hpp): both kernel sets vs Eigen.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gp_test_support.hpp"
#include "linalg.hpp"

namespace floe::gp {
namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

RowMat random_factor(std::size_t n, std::size_t ld, test::Rng& rng) {
  RowMat L = RowMat::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(ld));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < i; ++j) L(i, j) = rng.uniform(-1, 1) / std::sqrt(double(n));
    L(i, i) = rng.uniform(0.5, 2.0);
    for (std::size_t j = i + 1; j < ld; ++j) L(i, j) = 1e300;  // must never be read
  }
  return L;
}

class GpLinalg : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!detail::use_kernels(GetParam())) GTEST_SKIP() << GetParam() << " kernels not available on this CPU";
  }
  void TearDown() override {
    detail::use_kernels("avx512") || detail::use_kernels("avx2-fma") || detail::use_kernels("generic");
  }
};

TEST_P(GpLinalg, SolvesMatchEigen) {
  test::Rng rng(1);
  for (std::size_t n : {0, 1, 3, 4, 5, 17, 64, 101}) {
    const std::size_t ldl = n + 3;
    const RowMat L = random_factor(n, ldl, rng);
    const auto N = static_cast<Eigen::Index>(n);
    const Eigen::MatrixXd Ld = L.leftCols(N).triangularView<Eigen::Lower>();
    for (std::size_t m : {1, 4, 8, 12, 20, 24, 36, 7}) {
      const std::size_t ldb = m + 5;
      RowMat B = RowMat::Zero(N, static_cast<Eigen::Index>(ldb));
      for (Eigen::Index i = 0; i < B.rows(); ++i)
        for (std::size_t c = 0; c < ldb; ++c) B(i, static_cast<Eigen::Index>(c)) = rng.uniform(-1, 1);
      const Eigen::MatrixXd Bm = B.leftCols(static_cast<Eigen::Index>(m));
      RowMat F = B;
      detail::forward_solve(L.data(), ldl, n, F.data(), ldb, m);
      const Eigen::MatrixXd Fe = Ld.triangularView<Eigen::Lower>().solve(Bm);
      EXPECT_LE((F.leftCols(static_cast<Eigen::Index>(m)) - Fe).norm(), 1e-12 * (1 + Fe.norm())) << n << " " << m;
      EXPECT_EQ(F.rightCols(static_cast<Eigen::Index>(ldb - m)), B.rightCols(static_cast<Eigen::Index>(ldb - m)));
      for (std::size_t row_min : {std::size_t{0}, n / 3, n}) {
        RowMat K = B;
        detail::backward_solve(L.data(), ldl, n, K.data(), ldb, m, row_min);
        const Eigen::MatrixXd Ke = Ld.transpose().triangularView<Eigen::Upper>().solve(Bm);
        const auto rows = static_cast<Eigen::Index>(n - row_min);
        EXPECT_LE((K.block(static_cast<Eigen::Index>(row_min), 0, rows, static_cast<Eigen::Index>(m)) -
                   Ke.bottomRows(rows)).norm(),
                  1e-12 * (1 + Ke.norm()))
            << n << " " << m << " " << row_min;
        EXPECT_EQ(K.topRows(static_cast<Eigen::Index>(row_min)), B.topRows(static_cast<Eigen::Index>(row_min)));
      }
    }
    std::vector<double> b(n), c(n);
    for (auto& v : b) v = rng.uniform(-1, 1);
    c = b;
    detail::forward_solve_vector(L.data(), ldl, n, c.data());
    const Eigen::VectorXd bv = Eigen::Map<Eigen::VectorXd>(b.data(), N);
    EXPECT_LE((Eigen::Map<Eigen::VectorXd>(c.data(), N) - Ld.triangularView<Eigen::Lower>().solve(bv)).norm(), 1e-12 * (1 + bv.norm()));
    c = b;
    detail::backward_solve_vector(L.data(), ldl, n, c.data());
    EXPECT_LE((Eigen::Map<Eigen::VectorXd>(c.data(), N) - Ld.transpose().triangularView<Eigen::Upper>().solve(bv)).norm(),
              1e-12 * (1 + bv.norm()));
  }
}

// A column's result must not depend on the other columns (batch == single).
TEST_P(GpLinalg, ColumnsAreIndependent) {
  test::Rng rng(2);
  const std::size_t n = 37, ldl = 40, ldb = 24;
  const RowMat L = random_factor(n, ldl, rng);
  RowMat B(n, ldb);
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    for (Eigen::Index c = 0; c < B.cols(); ++c) B(i, c) = rng.uniform(-1, 1);
  RowMat all = B;
  detail::forward_solve(L.data(), ldl, n, all.data(), ldb, 24);
  detail::backward_solve(L.data(), ldl, n, all.data(), ldb, 24);
  for (std::size_t c0 : {0, 4, 12, 20}) {
    RowMat one = RowMat::Zero(n, 4);
    one = B.middleCols(static_cast<Eigen::Index>(c0), 4);
    detail::forward_solve(L.data(), ldl, n, one.data(), 4, 4);
    detail::backward_solve(L.data(), ldl, n, one.data(), 4, 4);
    EXPECT_EQ(one, all.middleCols(static_cast<Eigen::Index>(c0), 4));
  }
}

TEST_P(GpLinalg, ExpMatchesStdExp) {
  test::Rng rng(3);
  std::vector<double> x(1003), y;
  for (auto& v : x) v = rng.uniform(-700, 700);
  x[0] = 0.0;
  x[1] = -1e300;
  x[2] = std::nan("");
  x[3] = 1e-300;
  x[4] = -600.0;
  x[5] = -299.9;
  x[6] = -300.1;
  y = x;
  detail::exp_scaled(y.data(), y.size(), 0.25);
  EXPECT_TRUE(std::isnan(y[2]));
  EXPECT_EQ(y[1], 0.0);
  EXPECT_EQ(y[4], 0.0);
  EXPECT_EQ(y[6], 0.0);
  EXPECT_GT(y[5], 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == 1 || i == 2) continue;
    const double e = x[i] < -300 ? 0.0 : 0.25 * std::exp(x[i]);
    EXPECT_NEAR(y[i], e, 4e-16 * e) << x[i];
  }
}

// The SIMD sets promise one operation sequence per element (linalg.hpp):
// forward x_i = (b_i - sum_j L_ij x_j) / L_ii, one correctly rounded FMA per
// term in increasing j; backward x_i = (b_i - sum_s L_si x_s) / L_ii in
// decreasing s. Scalar std::fma in that order must give the same bits, for
// sizes that cross several row blocks, register-block remainders and a
// row_min inside a block.
TEST_P(GpLinalg, SimdSetsEqualTheScalarFmaSequence) {
  if (std::string(GetParam()) == "generic") GTEST_SKIP() << "the generic set uses no FMA";
  test::Rng rng(5);
  for (std::size_t n : {7, 53, 301}) {
    const std::size_t ldl = n + 3;
    const RowMat L = random_factor(n, ldl, rng);
    for (std::size_t m : {4, 8, 12, 20, 24, 28, 60, 80, 100}) {
      for (std::size_t row_min : {std::size_t{0}, std::size_t{5}, n / 3 + 1}) {
        const std::size_t ldb = m + 4;
        RowMat B(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(ldb));
        for (Eigen::Index i = 0; i < B.rows(); ++i)
          for (Eigen::Index c = 0; c < B.cols(); ++c) B(i, c) = rng.uniform(-1, 1);
        RowMat ref = B;
        for (std::size_t c = 0; c < m; ++c) {
          const auto col = static_cast<Eigen::Index>(c);
          for (std::size_t i = 0; i < n; ++i) {
            double acc = ref(static_cast<Eigen::Index>(i), col);
            for (std::size_t j = 0; j < i; ++j)
              acc = std::fma(-L(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), ref(static_cast<Eigen::Index>(j), col), acc);
            ref(static_cast<Eigen::Index>(i), col) = acc / L(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
          }
          for (std::size_t i = n; i-- > row_min;) {
            double acc = ref(static_cast<Eigen::Index>(i), col);
            for (std::size_t s = n; s-- > i + 1;)
              acc = std::fma(-L(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(i)), ref(static_cast<Eigen::Index>(s), col), acc);
            ref(static_cast<Eigen::Index>(i), col) = acc / L(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
          }
        }
        RowMat got = B;
        detail::forward_solve(L.data(), ldl, n, got.data(), ldb, m);
        detail::backward_solve(L.data(), ldl, n, got.data(), ldb, m, row_min);
        EXPECT_EQ(got, ref) << GetParam() << " n " << n << " m " << m << " row_min " << row_min;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, GpLinalg, ::testing::Values("generic", "avx2-fma", "avx512"));

// The two SIMD sets do the same arithmetic per element: identical results.
// n = 300 takes the blocked AVX-512 solves through several blocks of rows
// (both directions), their remainders and row_min inside a block.
TEST(GpLinalgSets, Avx512EqualsAvx2BitForBit) {
  if (!detail::use_kernels("avx512")) GTEST_SKIP() << "no AVX-512 on this CPU";
  test::Rng rng(4);
  for (std::size_t n : {53, 300}) {
    const std::size_t ldl = n + 3;
    const RowMat L = random_factor(n, ldl, rng);
    for (std::size_t m : {4, 8, 12, 20, 24, 28, 60, 80, 88}) {
      for (std::size_t row_min : {std::size_t{0}, std::size_t{5}, n / 3 + 1}) {
        const std::size_t ldb = m + (m % 8 == 4 ? 4 : 0);
        RowMat B(n, static_cast<Eigen::Index>(ldb));
        for (Eigen::Index i = 0; i < B.rows(); ++i)
          for (Eigen::Index c = 0; c < B.cols(); ++c) B(i, c) = rng.uniform(-1, 1);
        RowMat a = B, b = B;
        detail::use_kernels("avx512");
        detail::forward_solve(L.data(), ldl, n, a.data(), ldb, m);
        detail::backward_solve(L.data(), ldl, n, a.data(), ldb, m, row_min);
        ASSERT_TRUE(detail::use_kernels("avx2-fma"));
        detail::forward_solve(L.data(), ldl, n, b.data(), ldb, m);
        detail::backward_solve(L.data(), ldl, n, b.data(), ldb, m, row_min);
        EXPECT_EQ(a, b) << n << " " << m << " " << row_min;
      }
    }
  }
  // exp_scaled: 8 at a time and the AVX2 remainder, against AVX2 alone.
  std::vector<double> x(1003);
  for (auto& v : x) v = rng.uniform(-720, 720);
  x[10] = std::nan("");
  x[11] = -std::numeric_limits<double>::infinity();
  x[12] = -300.0;
  std::vector<double> a = x, b = x;
  detail::use_kernels("avx512");
  detail::exp_scaled(a.data(), a.size(), 0.7);
  ASSERT_TRUE(detail::use_kernels("avx2-fma"));
  detail::exp_scaled(b.data(), b.size(), 0.7);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(b[i])) {
      EXPECT_EQ(a[i], b[i]) << x[i];
    }
  EXPECT_TRUE(std::isnan(a[10]));
  EXPECT_EQ(a[11], 0.0);
  detail::use_kernels("avx512");
}

}  // namespace
}  // namespace floe::gp
