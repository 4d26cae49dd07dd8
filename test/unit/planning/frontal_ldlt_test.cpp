// FrontalLdlt against dense Eigen: solutions and inertia on random sparse
// symmetric indefinite matrices, KKT-like ones with zero diagonal blocks,
// and a singular one; and the MA27 route through Ipopt agrees with MUMPS.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "floe/planning/frontal_ldlt.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;

namespace {

struct Triplets {
  int n = 0;
  std::vector<int> r, c;
  std::vector<double> v;
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < v.size(); ++k) {
      A(r[k], c[k]) += v[k];
      if (r[k] != c[k]) A(c[k], r[k]) += v[k];
    }
    return A;
  }
};

// A banded chain of KKT-like stages: per stage 4 "variables" (random symmetric,
// possibly indefinite Hessian block) and 2 "constraints" (zero diagonal),
// coupled to the next stage. Entries come in random order, some duplicated.
Triplets kkt_chain(int stages, std::mt19937_64& rng, bool indefinite) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Triplets t;
  t.n = 6 * stages;
  const auto add = [&](int i, int j, double x) {
    if (U(rng) < 0.5) std::swap(i, j);  // either triangle
    if (U(rng) < 0.2) {                 // split into duplicates
      t.r.push_back(i), t.c.push_back(j), t.v.push_back(0.5 * x);
      x *= 0.5;
    }
    t.r.push_back(i), t.c.push_back(j), t.v.push_back(x);
  };
  for (int s = 0; s < stages; ++s) {
    const int v0 = 6 * s, c0 = 6 * s + 4;
    for (int a = 0; a < 4; ++a) {
      add(v0 + a, v0 + a, indefinite ? 2.0 * U(rng) : 1.0 + std::abs(U(rng)));
      for (int b = 0; b < a; ++b) add(v0 + a, v0 + b, 0.3 * U(rng));
    }
    for (int k = 0; k < 2; ++k) {
      add(c0 + k, c0 + k, 0.0);  // structural zero diagonal (as in Ipopt's KKT)
      for (int a = 0; a < 4; ++a) add(c0 + k, v0 + a, U(rng));
      if (s + 1 < stages)
        for (int a = 0; a < 2; ++a) add(c0 + k, 6 * (s + 1) + a, U(rng));
    }
  }
  std::vector<std::size_t> perm(t.v.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  Triplets s = t;
  for (std::size_t i = 0; i < perm.size(); ++i) s.r[i] = t.r[perm[i]], s.c[i] = t.c[perm[i]], s.v[i] = t.v[perm[i]];
  return s;
}

struct Factored {
  fp::FrontalLdlt::Status status;
  int negative = 0;
  std::vector<double> a;
  std::vector<int> iw;
};

Factored factor(const Triplets& t, double u) {
  std::vector<int> order(static_cast<std::size_t>(t.n));
  long re = 0, ie = 0;
  fp::FrontalLdlt::analyse(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), order.data(), re, ie);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < t.n; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i) << "order is a permutation";
  Factored f;
  long la = re, liw = ie, required = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    f.a.assign(static_cast<std::size_t>(la), 0.0);
    f.iw.assign(static_cast<std::size_t>(liw), 0);
    f.status = fp::FrontalLdlt::factor(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.v.data(), order.data(), u,
                                       f.a.data(), la, f.iw.data(), liw, f.negative, required);
    if (f.status == fp::FrontalLdlt::Status::NeedMoreReal) la = required;
    else if (f.status == fp::FrontalLdlt::Status::NeedMoreInt) liw = required;
    else break;
  }
  return f;
}

int dense_negative(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  return static_cast<int>((ev.array() < 0).count());
}

}  // namespace

TEST(FrontalLdlt, SolvesAndCountsInertiaOnKktChains) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const Triplets t = kkt_chain(2 + trial % 25, rng, trial % 2 == 0);
    const Eigen::MatrixXd A = t.dense();
    for (const double u : {1e-8, 0.1}) {
      const Factored f = factor(t, u);
      ASSERT_EQ(f.status, fp::FrontalLdlt::Status::Ok) << "trial " << trial;
      EXPECT_EQ(f.negative, dense_negative(A)) << "trial " << trial << " u " << u;
      Eigen::VectorXd b = Eigen::VectorXd::Random(t.n), x = b;
      fp::FrontalLdlt::solve(f.a.data(), f.iw.data(), x.data());
      EXPECT_LT((A * x - b).norm(), 1e-9 * (1 + A.norm() * x.norm())) << "trial " << trial << " u " << u;
    }
  }
}

TEST(FrontalLdlt, RandomSparseIndefinite) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    Triplets t;
    t.n = 5 + trial;
    for (int i = 0; i < t.n; ++i) {
      t.r.push_back(i), t.c.push_back(i), t.v.push_back(trial % 3 == 0 ? 0.0 : U(rng));
      for (int j = 0; j < i; ++j)
        if (U(rng) > 0.7) t.r.push_back(i), t.c.push_back(j), t.v.push_back(U(rng));
    }
    const Eigen::MatrixXd A = t.dense();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
    if (ev.cwiseAbs().minCoeff() < 1e-6) continue;  // (nearly) singular draw
    const Factored f = factor(t, 0.1);
    ASSERT_EQ(f.status, fp::FrontalLdlt::Status::Ok) << "trial " << trial;
    EXPECT_EQ(f.negative, dense_negative(A)) << "trial " << trial;
    Eigen::VectorXd b = Eigen::VectorXd::Random(t.n), x = b;
    fp::FrontalLdlt::solve(f.a.data(), f.iw.data(), x.data());
    EXPECT_LT((A * x - b).norm(), 1e-8 * (1 + A.norm() * x.norm())) << "trial " << trial;
  }
}

TEST(FrontalLdlt, ReportsASingularMatrix) {
  Triplets t;
  t.n = 3;
  // [[1, 1, 0], [1, 1, 0], [0, 0, 0]]: rank 1.
  t.r = {0, 1, 1, 2};
  t.c = {0, 0, 1, 2};
  t.v = {1.0, 1.0, 1.0, 0.0};
  EXPECT_EQ(factor(t, 0.1).status, fp::FrontalLdlt::Status::Singular);
}

TEST(FrontalLdlt, IpoptWithItMatchesMumps) {
  fp::SolverOptions mumps, frontal;
  mumps.linear_solver = "mumps";
  frontal.linear_solver = "frontal";
  fp::NlpSolver with_mumps(mumps), with_frontal(frontal);
  // The STP has one optimum: both must find it.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const fp::GeneratedStp g = fp::generate_stp(0, 600 + seed);
    const fp::Solution a = with_mumps.solve(g.problem), b = with_frontal.solve(g.problem);
    ASSERT_EQ(a.status, fp::SolveStatus::Solved);
    ASSERT_EQ(b.status, fp::SolveStatus::Solved);
    EXPECT_NEAR(a.objective, b.objective, 1e-7 * std::max(1.0, std::abs(a.objective))) << "seed " << seed;
    EXPECT_LT((a.inputs - b.inputs).cwiseAbs().maxCoeff(), 1e-4) << "seed " << seed;
  }
  // The LTP is non-convex: different rounding may end in different local optima; both must solve.
  for (const int n : {0, 100}) {
    const fp::GeneratedLtp g = fp::generate_ltp(n, 501 + static_cast<std::uint64_t>(n));
    EXPECT_EQ(with_mumps.solve(g.problem).status, fp::SolveStatus::Solved) << n;
    const fp::Solution b = with_frontal.solve(g.problem);
    EXPECT_EQ(b.status, fp::SolveStatus::Solved) << n;
    EXPECT_LE(b.max_constraint_violation, 1e-6) << n;
  }
}
